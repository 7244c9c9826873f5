// SQLite's C API, kept to this file (docs/study.md "Data").

#include "hrc/study/store.hpp"

#include <sqlite3.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <utility>

namespace hrc::study {
namespace {

std::string reason(sqlite3* db) { return db ? sqlite3_errmsg(db) : "out of memory"; }

}  // namespace

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr) != SQLITE_OK)
        throw StoreError("database: cannot prepare \"" + std::string(sql.substr(0, 60)) + "\": " + reason(db));
}

Statement::Statement(sqlite3* db, sqlite3_stmt* stmt, Store* owner, std::string sql)
    : db_(db), stmt_(stmt), owner_(owner), sql_(std::move(sql)) {}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)), owner_(other.owner_), sql_(std::move(other.sql_)) {}

Statement::~Statement() {
    if (!stmt_) return;
    if (owner_)
        owner_->give_back(std::move(sql_), stmt_);
    else
        sqlite3_finalize(stmt_);
}

Statement& Statement::bind(int index, const Value& value) {
    int rc = SQLITE_OK;
    if (std::holds_alternative<std::monostate>(value))
        rc = sqlite3_bind_null(stmt_, index);
    else if (const auto* i = std::get_if<std::int64_t>(&value))
        rc = sqlite3_bind_int64(stmt_, index, *i);
    else if (const auto* d = std::get_if<double>(&value))
        rc = sqlite3_bind_double(stmt_, index, *d);
    else {
        const std::string& s = std::get<std::string>(value);
        rc = sqlite3_bind_text(stmt_, index, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    }
    if (rc != SQLITE_OK)
        throw StoreError("database: cannot bind parameter " + std::to_string(index) + ": " + reason(db_));
    return *this;
}

bool Statement::step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(std::string("database: ") + reason(db_));
}

bool Statement::is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
std::int64_t Statement::integer(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::real(int column) const { return sqlite3_column_double(stmt_, column); }
std::string Statement::text(int column) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))) : std::string();
}

Store::Store(const std::filesystem::path& path, std::string_view schema, bool full) : path_(path) {
    const int rc = sqlite3_open_v2(path.c_str(), &db_,
                                   SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
    if (rc != SQLITE_OK) {
        const std::string why = reason(db_);
        sqlite3_close(db_);
        throw StoreError(path.string() + ": cannot open the database (" + why + ")");
    }
    try {
        sqlite3_busy_timeout(db_, 5000);  // another process (hrc study export) may hold a lock briefly
        // WAL: readers (an export while the study runs) never block the writer.
        // FULL: each commit is fsynced before the answer goes back, so an
        // acknowledged answer survives a power cut, not only a killed process.
        // NORMAL: a commit is in the OS's cache when the answer goes back, so it
        // survives the process being killed; only a crash of the machine may
        // lose the last commits (never corrupt the file).
        exec_locked("PRAGMA journal_mode=WAL");
        exec_locked(full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
        exec_locked("PRAGMA foreign_keys=ON");
        exec_locked(schema);
    } catch (const StoreError& e) {
        sqlite3_close(db_);
        throw StoreError(path.string() + ": " + e.what());
    }
}

Store::~Store() {
    for (auto& [sql, stmt] : cache_) sqlite3_finalize(stmt);
    sqlite3_close(db_);
    if (writer_lock_ >= 0) ::close(writer_lock_);
}

void Store::claim_single_writer() {
    if (writer_lock_ >= 0) return;
    // flock, not fcntl: SQLite's own locks are fcntl locks on the same file,
    // and the two kinds do not interact on Linux.
    const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw StoreError(path_.string() + ": cannot open the database to lock it (" + std::strerror(errno) + ")");
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int error = errno;
        ::close(fd);
        throw StoreError(path_.string() + (error == EWOULDBLOCK
                                               ? ": another hrc serve is using this database (one server per database)"
                                               : ": cannot lock the database (" + std::string(std::strerror(error)) + ")"));
    }
    writer_lock_ = fd;
}

void Store::give_back(std::string sql, sqlite3_stmt* stmt) noexcept {
    std::lock_guard lock(mutex_);
    sqlite3_reset(stmt);  // its error, if any, was thrown by step()
    sqlite3_clear_bindings(stmt);
    try {
        cache_.emplace(std::move(sql), stmt);
    } catch (...) {  // out of memory: the statement is simply not kept
        sqlite3_finalize(stmt);
    }
}

void Store::exec_locked(std::string_view sql) {
    char* message = nullptr;
    if (sqlite3_exec(db_, std::string(sql).c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
        const std::string why = message ? message : reason(db_);
        sqlite3_free(message);
        throw StoreError("database: " + why);
    }
}

Statement Store::prepare_locked(std::string_view sql, const std::vector<Value>& params) {
    std::string key(sql);
    sqlite3_stmt* stmt = nullptr;
    if (const auto it = cache_.find(key); it != cache_.end()) {
        stmt = it->second;
        cache_.erase(it);
    } else if (sqlite3_prepare_v3(db_, key.data(), static_cast<int>(key.size()), SQLITE_PREPARE_PERSISTENT, &stmt,
                                  nullptr) != SQLITE_OK) {
        throw StoreError("database: cannot prepare \"" + key.substr(0, 60) + "\": " + reason(db_));
    }
    Statement s(db_, stmt, this, std::move(key));
    for (std::size_t i = 0; i < params.size(); ++i) s.bind(static_cast<int>(i + 1), params[i]);
    return s;
}

int Store::run_locked(std::string_view sql, const std::vector<Value>& params) {
    Statement s = prepare_locked(sql, params);
    while (s.step()) {
    }
    return sqlite3_changes(db_);
}

int Store::run(std::string_view sql, const std::vector<Value>& params) {
    std::lock_guard lock(mutex_);
    return run_locked(sql, params);
}

std::optional<std::int64_t> Store::integer(std::string_view sql, const std::vector<Value>& params) {
    std::lock_guard lock(mutex_);
    Statement s = prepare_locked(sql, params);
    if (!s.step() || s.is_null(0)) return std::nullopt;
    return s.integer(0);
}

void Store::commit_unit(Unit unit) {
    Pending me{std::move(unit), false, nullptr};
    std::unique_lock queue_lock(queue_mutex_);
    queue_.push_back(&me);
    while (!me.done) {
        if (committing_) {
            queue_changed_.wait(queue_lock);
            continue;
        }
        // Leader: commit everything queued so far (this unit included) as one batch.
        committing_ = true;
        std::vector<Pending*> batch;
        batch.swap(queue_);
        queue_lock.unlock();
        commit_batch(batch);
        queue_lock.lock();
        for (Pending* p : batch) p->done = true;
        committing_ = false;
        queue_changed_.notify_all();
    }
    if (me.error) std::rethrow_exception(me.error);
}

void Store::commit_batch(const std::vector<Pending*>& batch) {
    std::lock_guard lock(mutex_);
    try {
        run_locked("BEGIN IMMEDIATE", {});
    } catch (...) {
        for (Pending* p : batch) p->error = std::current_exception();
        return;
    }
    for (Pending* p : batch) {
        // A failing unit is undone alone; the others of the batch are kept.
        run_locked("SAVEPOINT unit", {});
        try {
            for (const auto& [sql, params] : p->unit) run_locked(sql, params);
        } catch (...) {
            p->error = std::current_exception();
            run_locked("ROLLBACK TO unit", {});
        }
        run_locked("RELEASE unit", {});
    }
    try {
        run_locked("COMMIT", {});
    } catch (...) {
        for (Pending* p : batch)
            if (!p->error) p->error = std::current_exception();
        try {
            run_locked("ROLLBACK", {});
        } catch (...) {  // nothing more to undo
        }
    }
}

Store::Transaction::Transaction(Store& store, bool write) : store_(store), lock_(store.mutex_) {
    store_.run_locked(write ? "BEGIN IMMEDIATE" : "BEGIN", {});
}

Store::Transaction::~Transaction() {
    if (done_) return;
    try {
        store_.run_locked("ROLLBACK", {});
    } catch (...) {  // a destructor must not throw; the connection rolls back on close anyway
    }
}

int Store::Transaction::run(std::string_view sql, const std::vector<Value>& params) {
    return store_.run_locked(sql, params);
}

std::optional<std::int64_t> Store::Transaction::integer(std::string_view sql, const std::vector<Value>& params) {
    Statement s = store_.prepare_locked(sql, params);
    if (!s.step() || s.is_null(0)) return std::nullopt;
    return s.integer(0);
}

void Store::Transaction::commit() {
    store_.run_locked("COMMIT", {});
    done_ = true;
}

bool has_column(Store& store, const std::string& table, const std::string& column) {
    bool found = false;
    store.query("SELECT 1 FROM pragma_table_info(?) WHERE name = ?", {table, column},
                [&](Statement&) { found = true; });
    return found;
}

}  // namespace hrc::study
