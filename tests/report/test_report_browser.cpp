// The report in a real browser: headless Chromium loads the page of a real SLAM run (KITTI 05's first
// scans), and the test reads back what the page recorded: no JavaScript error (window.onerror writes
// into the hidden #js-errors and the title), the 3D viewer's "ready" marker, and a screenshot whose
// viewer area is not blank.
//
// The flags that give WebGL in headless Chromium 156 here (no GPU, no display), found by trying:
//   --headless=new --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader
// (--use-gl=swiftshader alone no longer gives a WebGL context; without --enable-unsafe-swiftshader
// the software fallback is deprecated and may be refused). --no-sandbox because the tests run as
// root; a throwaway --user-data-dir under the scratch dir; `timeout 60` in case the browser hangs.
// Chromium is installed by scripts/install-deps.sh: when it is missing the test fails, it does not skip.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "arbor/io/png.hpp"
#include "report_fixture.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string chromium_binary() {
  if (const char* env = std::getenv("ARBOR_CHROMIUM"); env && *env) return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

std::string chromium(const fs::path& scratch, const std::string& action, const fs::path& page) {
  return "timeout 60 " + chromium_binary() +
         " --headless=new --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader"
         " --no-first-run --disable-dev-shm-usage --user-data-dir=" +
         (scratch / "profile").string() + " --window-size=1280,900 --virtual-time-budget=3000 " + action +
         " file://" + fs::absolute(page).string();
}

/// The text of <pre id="js-errors">, or "<no error element>".
std::string error_element(const std::string& dom) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("<pre id=\"js-errors\"[^>]*>([^<]*)</pre>")))
    return "<no error element>";
  return m[1];
}

class ReportBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(chromium_binary().empty()) << "chromium not found (/usr/bin/chromium): "
                                               "scripts/install-deps.sh installs it; the report's browser "
                                               "test needs it";
    scratch_ = test::scratch_dir(std::string("report_browser_") +
                                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  fs::path scratch_;
};

TEST_F(ReportBrowser, RealRunReportLoadsWithoutErrorsAndDrawsTheMap) {
  const fs::path run = scratch_ / "run";
  const auto r =
      test::run_command(test::arbor_binary() + " run " + (test::data_dir() / "kitti/sequences/05").string() +
                        " --mode sc-ndt-icp --sensor hdl-64e --out " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep = test::run_command(test::arbor_binary() + " report " + run.string() + " --gt " +
                                     (test::data_dir() / "kitti/poses/05.txt").string());
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const fs::path page = run / "report.html";

  // One browser start for both (it dominates the test's time): the DOM after load, and the screenshot.
  const fs::path png = scratch_ / "report.png";
  const auto dom = test::run_command(chromium(scratch_, "--dump-dom --screenshot=" + png.string(), page));
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_EQ(error_element(dom.out), "");
  EXPECT_EQ(dom.out.find("<title>JS error:"), std::string::npos);
  EXPECT_NE(dom.out.find("<body data-viewer=\"ready\""), std::string::npos)
      << "the viewer did not render (no WebGL?)";
  std::smatch rect;
  ASSERT_TRUE(std::regex_search(dom.out, rect,
                                std::regex("id=\"viewer\" data-rect=\"(\\d+),(\\d+),(\\d+),(\\d+)\"")));
  const int x0 = std::stoi(rect[1]), y0 = std::stoi(rect[2]), w = std::stoi(rect[3]), h = std::stoi(rect[4]);
  ASSERT_GT(w, 200);
  ASSERT_GT(h, 200);

  int width = 0, height = 0;
  const std::vector<std::uint8_t> rgb = io::read_png_rgb(png, width, height);
  ASSERT_GE(width, x0 + w);
  ASSERT_GE(height, y0 + h) << "the viewer is not in the first screen";
  std::set<std::uint32_t> colours;
  std::size_t drawn = 0, total = 0;
  for (int y = y0 + 2; y < y0 + h - 2; ++y)
    for (int x = x0 + 2; x < x0 + w - 2; ++x) {
      const std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
      colours.insert((std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2]);
      // The viewer's background is #15191e; anything clearly different is a point or a line.
      drawn += std::abs(p[0] - 0x15) + std::abs(p[1] - 0x19) + std::abs(p[2] - 0x1e) > 30;
      ++total;
    }
  EXPECT_GT(colours.size(), 200u) << "the viewer area looks blank: " << png;
  EXPECT_GT(static_cast<double>(drawn) / static_cast<double>(total), 0.05) << png;
}

TEST_F(ReportBrowser, TheColourToggleWorksAndAnErrorIsRecordedWhereTheTestLooks) {
  const fs::path run = scratch_ / "synthetic";
  test::write_run_dir(run, "lego");
  const auto rep = test::run_command(test::arbor_binary() + " report " + run.string());
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const std::string html = test::read_text(run / "report.html");
  const std::string end = "</body></html>", grid = "<div class=\"grid2\">";
  ASSERT_NE(html.find(end), std::string::npos);
  ASSERT_NE(html.find(grid), std::string::npos);

  // Colouring by intensity after the first render, as a click on the toggle does.
  std::string toggled = html;
  toggled.insert(toggled.find(end),
                 "<script>var s = document.getElementById('viewer-colour'); s.value = 'intensity';"
                 "s.dispatchEvent(new Event('change')); document.body.dataset.toggled = s.value;</script>");
  test::write_text(run / "toggled.html", toggled);
  const auto ok = test::run_command(chromium(scratch_, "--dump-dom", run / "toggled.html"));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(error_element(ok.out), "");
  EXPECT_NE(ok.out.find("data-toggled=\"intensity\""), std::string::npos);
  EXPECT_NE(ok.out.find("data-viewer=\"ready\""), std::string::npos);

  // The negative control of the checks above: an error in the page must reach #js-errors and the title.
  std::string broken = html;
  broken.insert(broken.find(grid), "<script>undefinedFunctionOfTheTest();</script>");
  test::write_text(run / "broken.html", broken);
  const auto dom = test::run_command(chromium(scratch_, "--dump-dom", run / "broken.html"));
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_NE(error_element(dom.out).find("undefinedFunctionOfTheTest is not defined"), std::string::npos)
      << error_element(dom.out);
  EXPECT_NE(dom.out.find("<title>JS error:"), std::string::npos);
  // The viewer is a script of its own: an error before it does not stop it.
  EXPECT_NE(dom.out.find("<body data-viewer=\"ready\""), std::string::npos);
}

}  // namespace
}  // namespace arbor
