#pragma once
// SQLite behind a small RAII class (the C API stays in src/study/store.cpp): one
// connection, WAL journal; the study's own schema and statements are the
// StudyStore's (study_store.hpp); synchronous=FULL (the default) so that a committed
// answer or decision survives a killed server and a power cut, or NORMAL,
// which survives a killed server (docs/study.md "Data").

#include "hrc/error.hpp"

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace hrc::study {

/// A database that cannot be opened, a statement that fails: names the file and the reason.
class StoreError : public Error {
public:
    using Error::Error;
};

/// A value bound to a statement's parameter or read from a column.
using Value = std::variant<std::monostate, std::int64_t, double, std::string>;

class Store;

/// One prepared statement. A statement the Store lent from its cache goes
/// back to it (reset) on destruction; any other is finalized.
class Statement {
public:
    Statement(sqlite3* db, std::string_view sql);
    Statement(Statement&& other) noexcept;
    Statement& operator=(Statement&&) = delete;
    Statement(const Statement&) = delete;
    ~Statement();

    Statement& bind(int index, const Value& value);  // 1-based, as SQLite counts
    /// Runs to the next row: true while there is one.
    bool step();
    bool is_null(int column) const;  // 0-based
    std::int64_t integer(int column) const;
    double real(int column) const;
    std::string text(int column) const;

private:
    friend class Store;
    Statement(sqlite3* db, sqlite3_stmt* stmt, Store* owner, std::string sql);

    sqlite3* db_;
    sqlite3_stmt* stmt_ = nullptr;
    Store* owner_ = nullptr;  // the cache it returns to, if lent
    std::string sql_;         // its key there
};

/// The connection. Every member takes the connection's mutex only for the
/// statement it runs; Transaction holds it for the whole transaction.
class Store {
public:
    /// Opens (creates) the file; WAL and synchronous=FULL (`full`) or NORMAL; runs `schema`.
    Store(const std::filesystem::path& path, std::string_view schema, bool full = true);
    Store(const Store&) = delete;
    Store& operator=(const Store&) = delete;
    ~Store();

    /// Runs a statement with parameters and no result rows; returns the rows it changed.
    int run(std::string_view sql, const std::vector<Value>& params = {});
    /// Runs a query; calls `row` for each result row.
    template <class F>
    void query(std::string_view sql, const std::vector<Value>& params, F&& row) {
        std::lock_guard lock(mutex_);
        Statement s = prepare_locked(sql, params);
        while (s.step()) row(s);
    }
    /// Statements that commit together or not at all.
    using Unit = std::vector<std::pair<std::string, std::vector<Value>>>;
    /// Commits `unit` durably and returns once it is; throws StoreError when
    /// one of its statements fails (then none of them is kept). Units that
    /// other threads submit meanwhile share one transaction, and so one fsync,
    /// each in its own savepoint (group commit): many participants at once
    /// cost about one commit per batch instead of one each.
    void commit_unit(Unit unit);
    /// The first column of the first row (nullopt: no row or NULL).
    std::optional<std::int64_t> integer(std::string_view sql, const std::vector<Value>& params = {});

    /// BEGIN IMMEDIATE .. COMMIT under the connection's mutex; rolled back
    /// unless commit() is called (an exception leaves nothing half-written).
    class Transaction {
    public:
        /// `write`: BEGIN IMMEDIATE (takes the write lock now); else BEGIN, a read snapshot.
        explicit Transaction(Store& store, bool write = true);
        Transaction(const Transaction&) = delete;
        Transaction& operator=(const Transaction&) = delete;
        ~Transaction();
        int run(std::string_view sql, const std::vector<Value>& params = {});
        std::optional<std::int64_t> integer(std::string_view sql, const std::vector<Value>& params = {});
        void commit();

    private:
        Store& store_;
        std::unique_lock<std::recursive_mutex> lock_;
        bool done_ = false;
    };

    const std::filesystem::path& path() const { return path_; }

    /// Makes this process the database's only writer for as long as the Store
    /// lives (an advisory lock on the file, released when the process dies,
    /// even by SIGKILL): a second `hrc serve` on the same file is refused
    /// instead of writing behind the first one's back. Readers (`hrc study
    /// export`) are not affected. Throws StoreError when another process holds it.
    void claim_single_writer();

private:
    friend class Statement;
    /// A statement for `sql` with `params` bound: from the cache when one is
    /// free (parsing a statement costs more than running it), else newly prepared.
    Statement prepare_locked(std::string_view sql, const std::vector<Value>& params);
    int run_locked(std::string_view sql, const std::vector<Value>& params);
    void exec_locked(std::string_view sql);  // any SQL, several statements too; not cached
    void give_back(std::string sql, sqlite3_stmt* stmt) noexcept;

    struct Pending {
        Unit unit;
        bool done = false;
        std::exception_ptr error;
    };
    void commit_batch(const std::vector<Pending*>& batch);

    std::filesystem::path path_;
    sqlite3* db_ = nullptr;
    int writer_lock_ = -1;  // the file descriptor claim_single_writer() locked
    std::recursive_mutex mutex_;
    // Prepared statements not in use, by their SQL (the store's statements are a fixed few).
    std::unordered_multimap<std::string, sqlite3_stmt*> cache_;
    // Group commit: the queue of units and whether a thread is committing a batch.
    std::mutex queue_mutex_;
    std::condition_variable queue_changed_;
    std::vector<Pending*> queue_;
    bool committing_ = false;
};

/// Whether `table` has `column` (PRAGMA table_info).
bool has_column(Store& store, const std::string& table, const std::string& column);

}  // namespace hrc::study
