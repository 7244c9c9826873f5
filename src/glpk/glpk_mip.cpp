// The only file that includes glpk.h: loads a LinearModel into GLPK, solves it
// and reads the solution, with GLPK's errors turned into hrc::SolverError.
//
// Threads. Debian's GLPK keeps its environment (memory, terminal settings, the
// error hook) in thread-local storage, so every thread gets its own and
// problem objects must stay in the thread that made them: solve_mip creates
// and deletes its problem within the call. The environment is created by
// GLPK on first use in a thread and freed here when the thread exits (a
// thread_local guard calls glp_free_env), and right after a GLPK error.
//
// Errors. GLPK reports a broken precondition by calling the error hook and
// then abort(). The hook set here longjmps back to the guarded() call that
// made the failing GLPK call; the environment is then inconsistent, so it is
// freed (which frees every GLPK object of this thread, hence the generation
// counter that stops Problem's destructor from freeing twice) and the error
// becomes a SolverError carrying GLPK's message. Between the setjmp and the
// GLPK call there are only C frames and a lambda without objects to destroy,
// so the longjmp skips no destructor.

#include "glpk_mip.hpp"

#include "hrc/error.hpp"

#include <glpk.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <string>
#include <type_traits>

namespace hrc::glpk {

int LinearModel::add_col(double lb, double ub, double obj, bool integer) {
    cols_.push_back({lb, ub, obj, integer});
    return static_cast<int>(cols_.size()) - 1;
}

void LinearModel::add_entry(int col, double value) {
    entry_col_.push_back(col);
    entry_value_.push_back(value);
}

int LinearModel::end_row(double lb, double ub) {
    const int end = static_cast<int>(entry_col_.size());
    rows_.push_back({lb, ub, row_begin_, end});
    row_begin_ = end;
    return static_cast<int>(rows_.size()) - 1;
}

void LinearModel::discard_row() {
    entry_col_.resize(static_cast<std::size_t>(row_begin_));
    entry_value_.resize(static_cast<std::size_t>(row_begin_));
}

namespace {

// GLPK numbers rows and columns from 1; every conversion goes through here.
int glpk_index(int zero_based) { return zero_based + 1; }

// GLPK's bound kinds from a pair of bounds, infinite meaning none.
int glpk_bound_type(double lb, double ub) {
    const bool has_lb = std::isfinite(lb), has_ub = std::isfinite(ub);
    if (has_lb && has_ub) return lb == ub ? GLP_FX : GLP_DB;
    if (has_lb) return GLP_LO;
    if (has_ub) return GLP_UP;
    return GLP_FR;
}

// GLPK's error message, captured by the terminal hook (error output is the only
// output: glp_term_out is off, and GLPK turns it back on to report an error).
thread_local char glpk_message[1024] = {};
thread_local unsigned glpk_generation = 0;  // bumped whenever this thread's environment is freed

extern "C" int capture_output(void*, const char* text) {
    const std::size_t used = std::strlen(glpk_message);
    const std::size_t room = sizeof glpk_message - 1 - used;
    std::strncat(glpk_message, text, room);
    return 1;  // nonzero: GLPK prints nothing itself
}

extern "C" void on_glpk_error(void* info) { std::longjmp(*static_cast<std::jmp_buf*>(info), 1); }

// Frees this thread's GLPK environment when the thread exits.
struct ThreadEnvironment {
    bool used = false;
    ~ThreadEnvironment() {
        if (used) glp_free_env();
    }
};
thread_local ThreadEnvironment thread_environment;

[[noreturn]] void throw_glpk_error() {
    std::string text(glpk_message);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (char& c : text)
        if (c == '\n') c = ';';
    throw SolverError("GLPK internal error: " + (text.empty() ? std::string("(no message)") : text));
}

// Runs f, a lambda that only calls GLPK, with the error hook armed.
template <class F>
auto guarded(F&& f) -> decltype(f()) {
    std::jmp_buf jump;
    glpk_message[0] = '\0';
    glp_error_hook(on_glpk_error, &jump);
    if (setjmp(jump) != 0) {
        // Only glp_free_env may be called now; it also drops the hook.
        glp_free_env();
        ++glpk_generation;
        throw_glpk_error();
    }
    if constexpr (std::is_void_v<decltype(f())>) {
        f();
        glp_error_hook(nullptr, nullptr);
    } else {
        auto result = f();
        glp_error_hook(nullptr, nullptr);
        return result;
    }
}

// Per-thread setup before any GLPK work: silence, capture errors, free at exit.
void prepare_thread() {
    thread_environment.used = true;
    guarded([] {
        glp_term_out(GLP_OFF);
        glp_term_hook(capture_output, nullptr);
    });
}

// A problem object of this thread.
class Problem {
public:
    Problem() : generation_(glpk_generation) {
        prob_ = guarded([] { return glp_create_prob(); });
    }
    ~Problem() {
        if (prob_ != nullptr && generation_ == glpk_generation) glp_delete_prob(prob_);
    }
    Problem(const Problem&) = delete;
    Problem& operator=(const Problem&) = delete;
    glp_prob* get() const { return prob_; }

private:
    glp_prob* prob_ = nullptr;
    unsigned generation_ = 0;
};

void load(glp_prob* prob, const LinearModel& model) {
    // GLPK's arrays are 1-based: element 0 is unused.
    const std::size_t ne = model.entry_col().size();
    std::vector<int> ia(ne + 1), ja(ne + 1);
    std::vector<double> ar(ne + 1);
    for (int r = 0; r < model.n_rows(); ++r) {
        const auto& row = model.rows()[static_cast<std::size_t>(r)];
        for (int k = row.begin; k < row.end; ++k) {
            const auto e = static_cast<std::size_t>(glpk_index(k));
            ia[e] = glpk_index(r);
            ja[e] = glpk_index(model.entry_col()[static_cast<std::size_t>(k)]);
            ar[e] = model.entry_value()[static_cast<std::size_t>(k)];
        }
    }
    guarded([&] {
        glp_set_obj_dir(prob, GLP_MIN);
        if (model.n_rows() > 0) glp_add_rows(prob, model.n_rows());
        if (model.n_cols() > 0) glp_add_cols(prob, model.n_cols());
        for (int r = 0; r < model.n_rows(); ++r) {
            const auto& row = model.rows()[static_cast<std::size_t>(r)];
            glp_set_row_bnds(prob, glpk_index(r), glpk_bound_type(row.lb, row.ub), row.lb, row.ub);
        }
        for (int c = 0; c < model.n_cols(); ++c) {
            const auto& col = model.cols()[static_cast<std::size_t>(c)];
            glp_set_col_kind(prob, glpk_index(c), col.integer ? GLP_IV : GLP_CV);
            glp_set_col_bnds(prob, glpk_index(c), glpk_bound_type(col.lb, col.ub), col.lb, col.ub);
            glp_set_obj_coef(prob, glpk_index(c), col.obj);
        }
        glp_load_matrix(prob, static_cast<int>(ne), ia.data(), ja.data(), ar.data());
    });
}

// The warm start: at the first heuristic call, the given point becomes the incumbent.
struct WarmStart {
    const double* x = nullptr;  // 1-based, as glp_ios_heur_sol wants it
    bool offered = false;
    bool accepted = false;
};

extern "C" void offer_start(glp_tree* tree, void* info) {
    auto* warm = static_cast<WarmStart*>(info);
    if (warm->offered || glp_ios_reason(tree) != GLP_IHEUR) return;
    warm->offered = true;
    warm->accepted = glp_ios_heur_sol(tree, warm->x) == 0;
}

int milliseconds(double seconds) {
    const double ms = std::ceil(seconds * 1000.0);
    if (!(ms >= 1.0)) return 1;
    return ms >= static_cast<double>(INT_MAX) ? INT_MAX : static_cast<int>(ms);
}

// One attempt: a fresh problem object, optionally warm started (presolve off).
MipResult solve_once(const LinearModel& model, const MipSettings& settings, bool warm, double time_limit) {
    Problem problem;
    glp_prob* prob = problem.get();
    load(prob, model);

    glp_iocp parm;
    guarded([&] { glp_init_iocp(&parm); });
    parm.msg_lev = GLP_MSG_OFF;
    const bool use_presolve = settings.presolve && !warm;
    parm.presolve = use_presolve ? GLP_ON : GLP_OFF;
    const int cuts = settings.cuts ? GLP_ON : GLP_OFF;
    parm.mir_cuts = parm.gmi_cuts = parm.cov_cuts = parm.clq_cuts = cuts;
    parm.tm_lim = milliseconds(time_limit);
    parm.mip_gap = 0.0;
    parm.tol_obj = settings.tol_obj;
    if (settings.branch_last_fractional) parm.br_tech = GLP_BR_LFV;

    MipResult result;
    if (!use_presolve) {
        // Without the MIP presolver glp_intopt needs an optimal LP basis first.
        // Scaled, from an advanced basis, dual simplex: GLPK's default (primal
        // simplex on the unscaled model from the standard basis) has declared
        // these degenerate models infeasible when they were not.
        glp_smcp lp;
        guarded([&] {
            glp_init_smcp(&lp);
            glp_scale_prob(prob, GLP_SF_AUTO);
            glp_adv_basis(prob, 0);
        });
        lp.msg_lev = GLP_MSG_OFF;
        lp.meth = GLP_DUALP;
        lp.tm_lim = parm.tm_lim;
        const int code = guarded([&] { return glp_simplex(prob, &lp); });
        const int lp_status = guarded([&] { return glp_get_status(prob); });
        result.glpk_code = code;
        if (code == GLP_ETMLIM) {
            result.outcome = MipOutcome::no_solution;
            return result;
        }
        if (code == 0 && lp_status == GLP_NOFEAS && !warm) {
            result.outcome = MipOutcome::infeasible;
            return result;
        }
        if (code != 0 || lp_status != GLP_OPT) return result;  // failed
    }
    // Filled before glp_intopt so that the callback allocates nothing.
    std::vector<double> start_1based;
    WarmStart start;
    if (warm) {
        start_1based.assign(settings.start.size() + 1, 0.0);
        for (int c = 0; c < model.n_cols(); ++c)
            start_1based[static_cast<std::size_t>(glpk_index(c))] = settings.start[static_cast<std::size_t>(c)];
        start.x = start_1based.data();
        parm.cb_func = offer_start;
        parm.cb_info = &start;
    }
    const int code = guarded([&] { return glp_intopt(prob, &parm); });
    result.glpk_code = code;
    const int status = guarded([&] { return glp_mip_status(prob); });
    switch (code) {
        case 0:
        case GLP_ETMLIM:
        case GLP_EMIPGAP:
        case GLP_ESTOP:
            if (status == GLP_OPT && code == 0)
                result.outcome = MipOutcome::optimal;
            else if (status == GLP_OPT || status == GLP_FEAS)
                result.outcome = MipOutcome::feasible;
            else if (status == GLP_NOFEAS)
                result.outcome = MipOutcome::infeasible;
            else
                result.outcome = MipOutcome::no_solution;
            break;
        case GLP_ENOPFS: result.outcome = MipOutcome::infeasible; break;
        default: result.outcome = MipOutcome::failed; break;
    }
    // A model with a known feasible point is not infeasible: numerical trouble.
    if (warm && result.outcome == MipOutcome::infeasible) result.outcome = MipOutcome::failed;
    if (result.outcome == MipOutcome::optimal || result.outcome == MipOutcome::feasible) {
        result.x.resize(static_cast<std::size_t>(model.n_cols()));
        guarded([&] {
            for (int c = 0; c < model.n_cols(); ++c)
                result.x[static_cast<std::size_t>(c)] = glp_mip_col_val(prob, glpk_index(c));
            result.objective = glp_mip_obj_val(prob);
        });
    }
    return result;
}

}  // namespace

MipResult solve_mip(const LinearModel& model, const MipSettings& settings) {
    for (const auto& col : model.cols())
        if (!(col.lb <= col.ub)) throw SolverError("MILP model: a column has lower bound > upper bound");
    for (const auto& row : model.rows())
        if (!(row.lb <= row.ub)) throw SolverError("MILP model: a row has lower bound > upper bound");
    const bool warm = !settings.start.empty();
    if (warm && settings.start.size() != model.cols().size())
        throw SolverError("MILP model: the start point has " + std::to_string(settings.start.size()) + " values for " +
                          std::to_string(model.n_cols()) + " columns");
    prepare_thread();
    const auto started = std::chrono::steady_clock::now();
    if (warm) {
        const MipResult r = solve_once(model, settings, true, settings.time_limit);
        if (r.outcome != MipOutcome::failed) return r;
    }
    // No start, or the warm-started attempt failed numerically: GLPK's own way,
    // with the presolver, in the time left.
    const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return solve_once(model, settings, false, settings.time_limit - used);
}

void provoke_error() {
    prepare_thread();
    Problem problem;
    glp_prob* prob = problem.get();
    guarded([&] { glp_add_cols(prob, -1); });  // GLPK: "invalid number of columns"
}

}  // namespace hrc::glpk
