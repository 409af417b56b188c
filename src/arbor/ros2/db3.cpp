#include "arbor/ros2/db3.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <mutex>
#include <system_error>
#include <utility>

#include "arbor/io/error.hpp"

namespace arbor::ros2 {
namespace fs = std::filesystem;
namespace {

struct StmtDeleter {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtDeleter>;

struct DbDeleter {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
using Db = std::unique_ptr<sqlite3, DbDeleter>;

// A file: URI (sqlite's percent-encoding: everything but unreserved characters and '/').
std::string file_uri(const fs::path& file, const char* query) {
  static const char* hex = "0123456789ABCDEF";
  std::string uri = "file:";
  for (const unsigned char c : fs::absolute(file).string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += hex[c >> 4];
      uri += hex[c & 15];
    }
  }
  return uri + query;
}

Stmt prepare(sqlite3* db, const std::string& sql, const fs::path& file) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db);
    sqlite3_finalize(s);
    throw io::FormatError(file, "", "not a rosbag2 SQLite bag: " + why);
  }
  return Stmt(s);
}

}  // namespace

struct Db3File::Impl {
  fs::path path;
  Db db;
  std::vector<Db3Topic> topics;
  mutable std::mutex mutex;

  [[noreturn]] void fail(const std::string& message) const { throw io::FormatError(path, "", message); }

  int step(sqlite3_stmt* s) const {
    const int rc = sqlite3_step(s);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE)
      fail(std::string("corrupt SQLite bag: ") + sqlite3_errmsg(db.get()));
    return rc;
  }

  void open() {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw io::FileError(path, "", "does not exist or is not a file");
    if (::access(path.c_str(), R_OK) != 0) throw io::FileError(path, "", "cannot be read");
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(file_uri(path, "?immutable=1").c_str(), &raw,
                                   SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    db.reset(raw);
    if (rc != SQLITE_OK)
      fail(std::string("cannot open as SQLite: ") + (raw ? sqlite3_errmsg(raw) : "out of memory"));
    Stmt s = prepare(db.get(), "SELECT id, name, type, serialization_format FROM topics ORDER BY id", path);
    while (step(s.get()) == SQLITE_ROW) {
      Db3Topic t;
      t.id = sqlite3_column_int64(s.get(), 0);
      auto text = [&](int col) {
        const unsigned char* v = sqlite3_column_text(s.get(), col);
        return v ? std::string(reinterpret_cast<const char*>(v)) : std::string();
      };
      t.name = text(1);
      t.type = text(2);
      t.serialization_format = text(3);
      topics.push_back(std::move(t));
    }
    Stmt count = prepare(
        db.get(), "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id",
        path);
    while (step(count.get()) == SQLITE_ROW) {
      const std::int64_t id = sqlite3_column_int64(count.get(), 0);
      for (Db3Topic& t : topics) {
        if (t.id != id) continue;
        t.messages = static_cast<std::uint64_t>(sqlite3_column_int64(count.get(), 1));
        t.first_ns = sqlite3_column_int64(count.get(), 2);
        t.last_ns = sqlite3_column_int64(count.get(), 3);
      }
    }
  }
};

Db3File::Db3File(const fs::path& file) : impl_(std::make_unique<Impl>()) {
  impl_->path = file;
  impl_->open();
}
Db3File::~Db3File() = default;
Db3File::Db3File(Db3File&&) noexcept = default;
Db3File& Db3File::operator=(Db3File&&) noexcept = default;

const fs::path& Db3File::path() const { return impl_->path; }
const std::vector<Db3Topic>& Db3File::topics() const { return impl_->topics; }

std::vector<Db3MessageRef> Db3File::messages(std::int64_t topic_id) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Stmt s =
      prepare(impl_->db.get(), "SELECT id, timestamp FROM messages WHERE topic_id = ? ORDER BY timestamp, id",
              impl_->path);
  sqlite3_bind_int64(s.get(), 1, topic_id);
  std::vector<Db3MessageRef> out;
  while (impl_->step(s.get()) == SQLITE_ROW)
    out.push_back({sqlite3_column_int64(s.get(), 0), topic_id, sqlite3_column_int64(s.get(), 1)});
  return out;
}

std::vector<std::uint8_t> Db3File::read(std::int64_t row, std::size_t max_bytes) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const std::string sql =
      max_bytes > 0 ? "SELECT substr(data, 1, " + std::to_string(max_bytes) + ") FROM messages WHERE id = ?"
                    : std::string("SELECT data FROM messages WHERE id = ?");
  Stmt s = prepare(impl_->db.get(), sql, impl_->path);
  sqlite3_bind_int64(s.get(), 1, row);
  if (impl_->step(s.get()) != SQLITE_ROW) impl_->fail("message row " + std::to_string(row) + " is gone");
  const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(s.get(), 0));
  const int n = sqlite3_column_bytes(s.get(), 0);
  return p ? std::vector<std::uint8_t>(p, p + n) : std::vector<std::uint8_t>();
}

struct Db3Writer::Impl {
  fs::path path, temporary;
  Db db;
  Stmt insert;
  std::int64_t topics = 0;
  bool closed = false;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db.get(), sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string why = err ? err : "unknown";
      sqlite3_free(err);
      throw io::FileError(path, "", "cannot write the bag: " + why);
    }
  }
};

Db3Writer::Db3Writer(const fs::path& file) : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.path = file;
  w.temporary = file;
  w.temporary += ".tmp" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove(w.temporary, ec);
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(w.temporary.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  w.db.reset(raw);
  if (rc != SQLITE_OK) throw io::FileError(file, "", "cannot be created");
  w.exec(
      "PRAGMA journal_mode = MEMORY; PRAGMA synchronous = OFF;"
      "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
      "INSERT INTO schema VALUES (3, 'humble');"
      "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT "
      "NULL);"
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
      " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,"
      " data BLOB NOT NULL);"
      "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
      "BEGIN TRANSACTION;");
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(w.db.get(), "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &s,
                     nullptr);
  w.insert.reset(s);
}

Db3Writer::~Db3Writer() {
  if (impl_->closed) return;
  impl_->insert.reset();
  impl_->db.reset();
  std::error_code ec;
  fs::remove(impl_->temporary, ec);
}

std::int64_t Db3Writer::add_topic(const std::string& name, const std::string& type,
                                  const std::string& qos_profiles) {
  Impl& w = *impl_;
  sqlite3_stmt* raw = nullptr;
  sqlite3_prepare_v2(w.db.get(),
                     "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles) VALUES "
                     "(?, ?, ?, 'cdr', ?)",
                     -1, &raw, nullptr);
  Stmt s(raw);
  const std::int64_t id = ++w.topics;
  sqlite3_bind_int64(s.get(), 1, id);
  sqlite3_bind_text(s.get(), 2, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 3, type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 4, qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.get()) != SQLITE_DONE) throw io::FileError(w.path, "", "cannot add topic " + name);
  return id;
}

void Db3Writer::write(std::int64_t topic_id, std::int64_t log_time_ns,
                      const std::vector<std::uint8_t>& data) {
  Impl& w = *impl_;
  sqlite3_reset(w.insert.get());
  sqlite3_bind_int64(w.insert.get(), 1, topic_id);
  sqlite3_bind_int64(w.insert.get(), 2, log_time_ns);
  sqlite3_bind_blob64(w.insert.get(), 3, data.data(), data.size(), SQLITE_STATIC);
  if (sqlite3_step(w.insert.get()) != SQLITE_DONE)
    throw io::FileError(w.path, "", std::string("cannot write a message: ") + sqlite3_errmsg(w.db.get()));
}

void Db3Writer::close() {
  Impl& w = *impl_;
  if (w.closed) return;
  w.exec("COMMIT;");
  w.insert.reset();
  if (sqlite3_close(w.db.release()) != SQLITE_OK) throw io::FileError(w.path, "", "cannot be closed");
  std::error_code ec;
  fs::rename(w.temporary, w.path, ec);
  if (ec) throw io::FileError(w.path, "", "cannot be renamed into place: " + ec.message());
  w.closed = true;
}

}  // namespace arbor::ros2
