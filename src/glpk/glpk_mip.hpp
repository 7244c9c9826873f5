#pragma once
// A small, GLPK-free description of a MILP and one call that solves it with
// GLPK in the calling thread (src/glpk/glpk_mip.cpp is the only file that
// includes glpk.h). Indices here are 0-based; the GLPK side converts.

#include <limits>
#include <vector>

namespace hrc::glpk {

inline constexpr double inf = std::numeric_limits<double>::infinity();

/// Minimise c'x subject to row_lb <= A x <= row_ub, col_lb <= x <= col_ub,
/// some x integer. A missing bound is -inf or +inf.
class LinearModel {
public:
    int add_col(double lb, double ub, double obj, bool integer);
    void set_obj(int col, double obj) { cols_[static_cast<std::size_t>(col)].obj = obj; }

    /// Rows are built one at a time: add entries, then close the row with its bounds.
    void add_entry(int col, double value);
    int end_row(double lb, double ub);
    /// Drops the entries added since the last end_row.
    void discard_row();

    int n_cols() const { return static_cast<int>(cols_.size()); }
    int n_rows() const { return static_cast<int>(rows_.size()); }

    struct Col {
        double lb = 0, ub = inf, obj = 0;
        bool integer = false;
    };
    struct Row {
        double lb = -inf, ub = inf;
        int begin = 0, end = 0;  // into entry_col / entry_value
    };
    const std::vector<Col>& cols() const { return cols_; }
    const std::vector<Row>& rows() const { return rows_; }
    const std::vector<int>& entry_col() const { return entry_col_; }
    const std::vector<double>& entry_value() const { return entry_value_; }

private:
    std::vector<Col> cols_;
    std::vector<Row> rows_;
    std::vector<int> entry_col_;
    std::vector<double> entry_value_;
    int row_begin_ = 0;
};

struct MipSettings {
    double time_limit = 1.0;  // [s], rounded up to whole milliseconds (GLPK's tm_lim)
    /// A feasible point (one value per column) handed to GLPK as its first
    /// incumbent. GLPK's MIP presolver is then off for the solve: with it on,
    /// an incumbent that was already optimal made glp_intopt report GLP_OPT
    /// with objective 0 and garbage columns (docs/allocation.md, GLPK settings).
    std::vector<double> start;
    bool presolve = true;  // when there is no start
    bool cuts = false;     // MIR, Gomory, cover and clique cuts together
    /// Branch on the last fractional column (GLP_BR_LFV) rather than GLPK's
    /// default Driebeck-Tomlin heuristic, for models whose column order makes that work.
    bool branch_last_fractional = false;
    double tol_obj = 1e-9;  // GLPK's relative pruning tolerance (its default 1e-7 is too coarse here)
};

enum class MipOutcome {
    optimal,      ///< proven optimal; x holds the solution
    feasible,     ///< stopped (time limit) with an integer solution in x
    no_solution,  ///< stopped (time limit) before any integer solution
    infeasible,   ///< the model has no integer solution
    failed,       ///< GLPK could not solve it (numerical trouble); x is empty
};

struct MipResult {
    MipOutcome outcome = MipOutcome::failed;
    std::vector<double> x;  // per column, when an integer solution exists
    double objective = 0;
    int glpk_code = 0;  // glp_intopt's return code, for messages
};

/// Solves the model in a fresh GLPK problem object of this thread, with GLPK's
/// terminal output off and its error hook set: a GLPK internal error frees
/// this thread's GLPK environment and throws hrc::SolverError.
MipResult solve_mip(const LinearModel& model, const MipSettings& settings);

/// Makes GLPK report an error (tests the error hook); throws hrc::SolverError.
void provoke_error();

}  // namespace hrc::glpk
