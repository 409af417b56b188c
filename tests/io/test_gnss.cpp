#include "arbor/io/gnss.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "arbor/io/error.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

const GeodeticFix kOrigin{0.0, 37.07420, 117.91777, 12.0};

using test::write_file;

// "$<body>*HH" with the NMEA checksum: XOR of every character between '$' and '*'.
std::string nmea(const std::string& body) {
  unsigned sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  char hex[4];
  std::snprintf(hex, sizeof(hex), "%02X", sum);
  return "$" + body + "*" + hex + "\r\n";
}

// The FormatError message of fn(), or a marker that makes the caller's substring checks fail.
std::string format_error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "<no FormatError>";
}

Trajectory enu_grid() {
  Trajectory t;
  double stamp = 100.0;
  for (double e = -2000.0; e <= 2000.0; e += 500.0) {
    for (double n = -2000.0; n <= 2000.0; n += 500.0) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() << e + 0.123, n - 0.456, 0.01 * e - 0.02 * n;
      t.poses.push_back(T);
      t.stamps_s.push_back(stamp += 0.1);
    }
  }
  return t;
}

TEST(Gnss, EnuToGeodeticAndBackWithinMillimetre) {
  const Trajectory enu = enu_grid();
  const std::vector<GeodeticFix> fixes = enu_to_gnss(enu, kOrigin);
  ASSERT_EQ(fixes.size(), enu.size());
  const Trajectory back = gnss_to_enu(fixes, kOrigin);
  ASSERT_EQ(back.size(), enu.size());
  EXPECT_FALSE(back.has_orientation);
  for (std::size_t i = 0; i < enu.size(); ++i) {
    EXPECT_LT((back.poses[i].translation() - enu.poses[i].translation()).norm(), 1e-3) << i;
    EXPECT_TRUE(back.poses[i].linear().isIdentity());
    EXPECT_DOUBLE_EQ(back.stamps_s[i], enu.stamps_s[i]);
  }
  // Through a CSV file (9 decimals of a degree) the error is still below a millimetre.
  const fs::path dir = test::scratch_dir("gnss_csv_round_trip");
  write_gnss_csv(dir / "fix.csv", fixes);
  const Trajectory from_file = gnss_to_enu(read_gnss_csv(dir / "fix.csv"), kOrigin);
  ASSERT_EQ(from_file.size(), enu.size());
  for (std::size_t i = 0; i < enu.size(); ++i) {
    EXPECT_LT((from_file.poses[i].translation() - enu.poses[i].translation()).norm(), 1e-3) << i;
    EXPECT_NEAR(from_file.stamps_s[i], enu.stamps_s[i], 1e-9);
  }
}

TEST(Gnss, EnuAxesPointEastNorthUp) {
  const std::vector<GeodeticFix> fixes = {
      kOrigin,
      {1.0, kOrigin.lat_deg + 0.001, kOrigin.lon_deg, kOrigin.alt_m},
      {2.0, kOrigin.lat_deg, kOrigin.lon_deg + 0.001, kOrigin.alt_m + 5.0}};
  const Trajectory enu = gnss_to_enu(fixes);  // origin: first fix
  ASSERT_EQ(enu.size(), 3u);
  EXPECT_LT(enu.poses[0].translation().norm(), 1e-9);
  EXPECT_NEAR(enu.poses[1].translation().y(), 111.0, 0.5);  // 0.001 deg of latitude is about 111 m
  EXPECT_NEAR(enu.poses[1].translation().x(), 0.0, 1e-6);
  EXPECT_NEAR(enu.poses[2].translation().x(), 111.0 * std::cos(kOrigin.lat_deg * M_PI / 180.0), 0.5);
  EXPECT_NEAR(enu.poses[2].translation().z(), 5.0, 0.01);
  EXPECT_TRUE(gnss_to_enu({}).empty());
}

TEST(Gnss, InvalidArgumentsThrow) {
  Trajectory untimed = enu_grid();
  untimed.stamps_s.clear();
  EXPECT_THROW(enu_to_gnss(untimed, kOrigin), std::invalid_argument);
  const fs::path dir = test::scratch_dir("gnss_bad_write");
  EXPECT_THROW(write_gnss_csv(dir / "a.csv", {{0.0, std::nan(""), 1.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW(write_gnss_csv(dir / "a.csv", {{0.0, 91.0, 1.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW(gnss_to_enu({{0.0, 1.0, 200.0, 2.0}}), std::invalid_argument);
}

TEST(GnssCsv, ColumnsByHeaderNameAndExtraColumnsIgnored) {
  const fs::path dir = test::scratch_dir("gnss_csv_order");
  const fs::path f = write_file(dir, "a.csv",
                                "lon, alt,t,lat,quality\r\n117.9,10.5,1.25,37.07,fixed\r\n\r\n"
                                "-117.8,-3,2.5,-37.1,float\r\n");
  const std::vector<GeodeticFix> fixes = read_gnss_csv(f);
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_DOUBLE_EQ(fixes[0].t, 1.25);
  EXPECT_DOUBLE_EQ(fixes[0].lat_deg, 37.07);
  EXPECT_DOUBLE_EQ(fixes[0].lon_deg, 117.9);
  EXPECT_DOUBLE_EQ(fixes[0].alt_m, 10.5);
  EXPECT_DOUBLE_EQ(fixes[1].lat_deg, -37.1);
  EXPECT_DOUBLE_EQ(fixes[1].alt_m, -3.0);
}

TEST(GnssCsv, RejectsBadHeaderColumnsAndValues) {
  const fs::path dir = test::scratch_dir("gnss_csv_bad");
  const std::string header = "t,lat,lon,alt\n";
  const std::string no_t =
      format_error_of([&] { read_gnss_csv(write_file(dir, "a.csv", "time,lat,lon,alt\n1,2,3,4\n")); });
  EXPECT_CONTAINS(no_t, "a.csv: line 1");
  EXPECT_CONTAINS(no_t, "'t'");
  const std::string twice =
      format_error_of([&] { read_gnss_csv(write_file(dir, "b.csv", "t,lat,lon,alt,lat\n")); });
  EXPECT_CONTAINS(twice, "'lat' appears twice");
  const std::string columns =
      format_error_of([&] { read_gnss_csv(write_file(dir, "c.csv", header + "1,2,3,4\n1,2,3\n")); });
  EXPECT_CONTAINS(columns, "line 3: expected 4 columns (as in the header), found 3");
  const std::string nan =
      format_error_of([&] { read_gnss_csv(write_file(dir, "d.csv", header + "1,nan,3,4\n")); });
  EXPECT_CONTAINS(nan, "line 2");
  EXPECT_CONTAINS(nan, "lat");
  const std::string lat =
      format_error_of([&] { read_gnss_csv(write_file(dir, "e.csv", header + "1,90.5,3,4\n")); });
  EXPECT_CONTAINS(lat, "latitude 90.5 out of range");
  const std::string lon =
      format_error_of([&] { read_gnss_csv(write_file(dir, "f.csv", header + "1,9,-181,4\n")); });
  EXPECT_CONTAINS(lon, "longitude -181 out of range");
  EXPECT_CONTAINS(format_error_of([&] { read_gnss_csv(write_file(dir, "g.csv", header)); }), "no data rows");
  EXPECT_CONTAINS(format_error_of([&] { read_gnss_csv(write_file(dir, "h.csv", "\n")); }), "empty file");
  EXPECT_THROW(read_gnss_csv(dir / "missing.csv"), FileError);
}

TEST(Nmea, ParsesGgaOfAnyTalkerSkipsNoFixAndWrapsMidnight) {
  const fs::path dir = test::scratch_dir("nmea_good");
  const std::string log = nmea("GPGGA,235959.50,3704.4520,N,11755.0662,E,1,08,0.9,12.5,M,-3.2,M,,") +
                          nmea("GPRMC,235959.50,A,3704.4520,N,11755.0662,E,0.5,54.7,191194,020.3,E") + "\n" +
                          nmea("GPGGA,000000.00,,,,,0,00,,,M,,M,,") +
                          nmea("GNGGA,000000.50,3704.4580,N,11755.0722,E,4,12,0.6,12.7,M,-3.2,M,1.0,0001") +
                          "$GPGGA,000001.25,3704.4520,S,11755.0662,W,2,08,0.9,13.0,M,,M,,\n";
  const std::vector<GeodeticFix> fixes = read_nmea_gga(write_file(dir, "log.nmea", log));
  ASSERT_EQ(fixes.size(), 3u);
  EXPECT_DOUBLE_EQ(fixes[0].t, 23 * 3600.0 + 59 * 60.0 + 59.5);
  EXPECT_NEAR(fixes[0].lat_deg, 37.07420, 1e-12);
  EXPECT_NEAR(fixes[0].lon_deg, 117.91777, 1e-12);
  EXPECT_NEAR(fixes[0].alt_m, 12.5 - 3.2, 1e-12);  // ellipsoidal = MSL + geoid separation
  EXPECT_DOUBLE_EQ(fixes[1].t, 86400.5);           // next day
  EXPECT_NEAR(fixes[1].lat_deg, 37.0743, 1e-12);
  EXPECT_DOUBLE_EQ(fixes[2].t, 86401.25);
  EXPECT_NEAR(fixes[2].lat_deg, -37.07420, 1e-12);
  EXPECT_NEAR(fixes[2].lon_deg, -117.91777, 1e-12);
  EXPECT_DOUBLE_EQ(fixes[2].alt_m, 13.0);  // no separation given: MSL
}

TEST(Nmea, RejectsBadChecksumWithLine) {
  const fs::path dir = test::scratch_dir("nmea_checksum");
  std::string bad = nmea("GPGGA,120000.00,3704.4520,N,11755.0662,E,1,08,0.9,12.5,M,-3.2,M,,");
  bad[bad.find('*') + 1] = bad[bad.find('*') + 1] == '0' ? '1' : '0';
  const std::string good = nmea("GPGGA,115959.00,3704.4520,N,11755.0662,E,1,08,0.9,12.5,M,-3.2,M,,");
  const std::string what = format_error_of([&] { read_nmea_gga(write_file(dir, "a.nmea", good + bad)); });
  EXPECT_CONTAINS(what, "a.nmea: line 2: bad checksum");
  const std::string malformed =
      format_error_of([&] { read_nmea_gga(write_file(dir, "b.nmea", "$GPGGA,1*G1\n")); });
  EXPECT_CONTAINS(malformed, "line 1: malformed checksum");
}

TEST(Nmea, RejectsMalformedSentencesAndFilesWithoutFix) {
  const fs::path dir = test::scratch_dir("nmea_bad");
  const auto error_of = [&](const std::string& content) {
    return format_error_of([&] { read_nmea_gga(write_file(dir, "x.nmea", content)); });
  };
  EXPECT_CONTAINS(error_of(nmea("GPGGA,000000.00,,,,,0,00,,,M,,M,,") + nmea("GPRMC,1,V")), "no GGA sentence");
  EXPECT_CONTAINS(error_of(nmea("GPGGA,120000.00,3704.4520,N,11755.0662,E,1,08,0.9,,M,,M,,")),
                  "GGA altitude");
  EXPECT_CONTAINS(error_of(nmea("GPGGA,120000.00,3704.4520,X,11755.0662,E,1,08,0.9,1,M,,M,,")), "hemisphere");
  EXPECT_CONTAINS(error_of(nmea("GPGGA,126000.00,3704.4520,N,11755.0662,E,1,08,0.9,1,M,,M,,")), "GGA time");
  EXPECT_CONTAINS(error_of(nmea("GPGGA,120000.00,3770.0000,N,11755.0662,E,1,08,0.9,1,M,,M,,")), "ddmm.mmmm");
  EXPECT_CONTAINS(error_of(nmea("GPGGA,120000.00,3704.4520,N")), "expected at least 11");
  EXPECT_CONTAINS(error_of("GPGGA without dollar\n"), "line 1: expected an NMEA sentence");
  const std::string back = error_of(nmea("GPGGA,120000.00,3704.4520,N,11755.0662,E,1,08,0.9,1,M,,M,,") +
                                    nmea("GPGGA,115900.00,3704.4520,N,11755.0662,E,1,08,0.9,1,M,,M,,"));
  EXPECT_CONTAINS(back, "line 2: GGA time goes backwards");
}

TEST(GnssTrajectory, ChoosesNmeaOrCsvByContent) {
  const fs::path dir = test::scratch_dir("gnss_trajectory");
  const fs::path log =
      write_file(dir, "a.txt",
                 "\n" + nmea("GPGGA,120000.00,3704.4520,N,11755.0662,E,1,08,0.9,12.5,M,-3.2,M,,") +
                     nmea("GPGGA,120001.00,3704.4520,N,11755.0672,E,1,08,0.9,12.5,M,-3.2,M,,"));
  const Trajectory from_nmea = read_gnss_trajectory(log);
  ASSERT_EQ(from_nmea.size(), 2u);
  EXPECT_FALSE(from_nmea.has_orientation);
  EXPECT_NEAR(from_nmea.poses[1].translation().x(), 1.48, 0.02);  // 0.001' of longitude at 37 deg N
  EXPECT_NEAR(from_nmea.stamps_s[1] - from_nmea.stamps_s[0], 1.0, 1e-12);
  const fs::path csv =
      write_file(dir, "b.txt", "t,lat,lon,alt\n0,37.0742,117.91777,9.3\n1,37.0742,117.91778,9.3\n");
  const Trajectory from_csv = read_gnss_trajectory(csv);
  ASSERT_EQ(from_csv.size(), 2u);
  EXPECT_NEAR(from_csv.poses[1].translation().x(), 0.89, 0.01);
}

}  // namespace
}  // namespace arbor::io
