// The guarded NLopt LD_SLSQP driver of core/design/slsqp.py `minimize`, in C++: the same
// rules line by line (the evaluation cache, the stall rule, the points kept, the stop on a
// non-finite value or an error, the re-check of the kept points), so that with the same
// evaluation and the same NLopt build it stops at the same point. The Python driver stays
// the reference (tests/design/test_native_driver.py compares the two).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "nlopt_c.hpp"

namespace auv {

// The rows at one point: y = [f, eq (m_eq), ineq (m_in)], J = dy/dx [rows, n] (row-major) if `grad`.
struct Point {
  std::vector<double> y, J;
  bool grad = false;
};

// An evaluation refused x: `index` is the θ entry at fault (−1: x as a whole).
struct EvaluationError {
  int index;
  std::string message;
};

using RowsFn = std::function<void(const double* x, bool grad, Point& out)>;  // throws EvaluationError
using StopFn = std::function<bool()>;                                         // the caller's cancel check

struct DriverOptions {
  int algorithm = 40;  // NLOPT_LD_SLSQP (given by the caller, from the nlopt module)
  int max_eval = 1000;
  double xtol_rel = 1e-8, ftol_rel = 1e-10;
  double max_time_s = -1.0;  // < 0: no time limit
  int stall_iters = -1;      // < 0: no stall rule
  double stall_rtol = 1e-4, stall_violation = 1e-3;
};

constexpr int kStalledConverged = 7, kStalledInfeasible = 8;  // core.design.slsqp STALLED_*
constexpr double kStallPenalty = 10.0;                         // STALL_PENALTY
constexpr int kInfeasibleStallFactor = 3;                      // INFEASIBLE_STALL_FACTOR
constexpr double kInfeasibleRtol = 0.01;                       // INFEASIBLE_RTOL

struct DriverResult {
  std::vector<double> x;
  double fun = std::numeric_limits<double>::quiet_NaN();
  bool success = false;
  int status = 0;
  std::string message;
  int nit = 0, nfev = 0;
  double maxcv = std::numeric_limits<double>::infinity();
  bool has_reason = false;
  std::string reason;
  double eval_s = 0.0;
};

class SlsqpDriver {
 public:
  SlsqpDriver(const NloptApi& api, RowsFn rows, int n, int m_eq, int m_in, std::vector<double> lower,
              std::vector<double> upper, std::vector<double> eq_tol, std::vector<double> in_tol,
              std::vector<std::string> names, StopFn should_stop, DriverOptions o)
      : api_(api), rows_(std::move(rows)), n_(n), m_eq_(m_eq), m_in_(m_in), lower_(std::move(lower)),
        upper_(std::move(upper)), eq_tol_(std::move(eq_tol)), in_tol_(std::move(in_tol)), names_(std::move(names)),
        should_stop_(std::move(should_stop)), o_(o) {}

  DriverResult minimize(std::vector<double> x0) {
    for (int i = 0; i < n_; ++i) x0[i] = clip(x0[i], i);
    NloptApi::Opt opt = api_.create(o_.algorithm, unsigned(n_));
    if (!opt) throw std::bad_alloc();
    opt_ = opt;
    api_.set_min_objective(opt, &SlsqpDriver::objective, this);
    if (m_eq_) api_.add_equality_mconstraint(opt, unsigned(m_eq_), &SlsqpDriver::equalities, this, eq_tol_.data());
    if (m_in_) api_.add_inequality_mconstraint(opt, unsigned(m_in_), &SlsqpDriver::inequalities, this, in_tol_.data());
    api_.set_lower_bounds(opt, lower_.data());
    api_.set_upper_bounds(opt, upper_.data());
    api_.set_maxeval(opt, o_.max_eval);
    api_.set_xtol_rel(opt, o_.xtol_rel);
    api_.set_ftol_rel(opt, o_.ftol_rel);
    if (o_.max_time_s >= 0.0) api_.set_maxtime(opt, o_.max_time_s);

    // NLopt from x0: the point it returns (x0 if it failed) and its code (slsqp._optimize)
    std::vector<double> x = x0;
    double f_opt = 0.0;
    const int code = api_.optimize(opt, x.data(), &f_opt);
    std::vector<double> x_out = code < 0 ? x0 : x;
    if (code == kNloptRoundoffLimited) {
      set_reason("roundoff limited");
    } else if (code == kNloptFailure || code == kNloptInvalidArgs || code == kNloptOutOfMemory) {
      const char* msg = api_.get_errmsg(opt);
      if (code == kNloptFailure) set_reason(std::string("NLopt RuntimeError: ") + (msg ? msg : "nlopt failure"));
      else if (code == kNloptInvalidArgs)
        set_reason(std::string("NLopt ValueError: ") + (msg ? msg : "nlopt invalid argument"));
      else set_reason("NLopt MemoryError: std::bad_alloc");
    }
    if (code == kNloptForcedStop && !has_reason_ && !stalled_) set_reason("forced stop");
    api_.destroy(opt);
    opt_ = nullptr;

    // the returned point and the kept ones, re-checked from scratch (slsqp._best_verified)
    std::vector<const std::vector<double>*> points{&x_out};
    for (const auto* p : {&best_x_, &best_merit_x_, &best_any_x_, &last_x_})
      if (!p->empty()) points.push_back(p);
    DriverResult r;
    double viol = 0.0, f = 0.0;
    if (!best_verified(points, viol, f, r.x)) {
      r.x = best_any_x_.empty() ? x0 : best_any_x_;
      viol = best_viol_;
      f = std::numeric_limits<double>::quiet_NaN();
    }
    r.fun = f;
    r.success = viol <= 0.0 && std::isfinite(f);
    r.status = stalled_ == 1 ? kStalledConverged : stalled_ == 2 ? kStalledInfeasible : code;
    r.message = stalled_ == 1 ? "stalled (converged)" : stalled_ == 2 ? "stalled (infeasible)" : message(code);
    r.nit = n_grad_;
    r.nfev = n_eval_;
    r.maxcv = std::isfinite(viol) ? std::max(viol, 0.0) : std::numeric_limits<double>::infinity();
    r.has_reason = has_reason_;
    r.reason = reason_;
    r.eval_s = eval_s_;
    return r;
  }

 private:
  // ---- the points (slsqp._Run.at) -------------------------------------------------
  double clip(double v, int i) const { return std::min(std::max(v, lower_[i]), upper_[i]); }  // np.clip

  // Largest amount by which a constraint misses its tolerance (0 if feasible): slsqp.violation
  double violation(const std::vector<double>& y) const {
    double worst = 0.0;
    if (m_eq_) {
      double w = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < m_eq_; ++i) w = std::max(w, std::abs(y[1 + i]) - eq_tol_[i]);
      worst = std::max(worst, w);
    }
    if (m_in_) {
      double w = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < m_in_; ++i) w = std::max(w, y[1 + m_eq_ + i] - in_tol_[i]);
      worst = std::max(worst, w);
    }
    return worst;
  }

  static bool finite(const Point& p) {
    for (double v : p.y)
      if (!std::isfinite(v)) return false;
    if (p.grad)
      for (double v : p.J)
        if (!std::isfinite(v)) return false;
    return true;
  }

  // rows_ at x, timed; false (and the reason) on an evaluation error
  bool eval(const double* x, bool grad, Point& out) {
    const auto t = std::chrono::steady_clock::now();
    bool ok = true;
    try {
      rows_(x, grad, out);
    } catch (const EvaluationError& e) {
      last_error_ = "error in evaluation: InputError: " +
                    (e.index >= 0 && e.index < int(names_.size()) ? names_[e.index] : std::string("x")) + ": " +
                    e.message;
      ok = false;
    } catch (const std::exception& e) {
      last_error_ = std::string("error in evaluation: RuntimeError: ") + e.what();
      ok = false;
    }
    eval_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    return ok;
  }

  void set_reason(const std::string& why) {
    if (!has_reason_) has_reason_ = true, reason_ = why;
  }
  void stop(const std::string& why) {
    set_reason(why);
    api_.force_stop(opt_);
  }

  const Point* at(const double* x, bool need_grad) {
    if (has_reason_) return nullptr;
    const bool same = have_ && std::memcmp(key_.data(), x, sizeof(double) * n_) == 0;
    if (same && (ev_.grad || !need_grad)) return &ev_;
    if (should_stop_ && should_stop_()) {
      stop("cancelled");
      return nullptr;
    }
    Point p;
    if (!eval(x, need_grad, p)) {
      stop(last_error_);
      return nullptr;
    }
    ++n_eval_;
    if (need_grad) ++n_grad_;
    if (!finite(p)) {
      stop("non-finite value or gradient");
      return nullptr;
    }
    key_.assign(x, x + n_);
    have_ = true;
    ev_ = std::move(p);
    const double viol = violation(ev_.y), f = ev_.y[0];
    if (viol <= 0.0 && f < best_f_) best_x_ = key_, best_f_ = f;
    if (need_grad) {
      last_x_ = key_;
      if (o_.stall_iters >= 0) progress(f, viol);
    }
    if (viol < best_viol_) best_viol_ = viol, best_any_x_ = key_;
    return &ev_;
  }

  // Gradient evaluations since the best merit last improved (slsqp._Run.progress)
  void progress(double f, double viol) {
    const int stall_iters = o_.stall_iters;
    if (!std::isfinite(best_merit_)) {  // nowhere near feasible yet: is the violation falling?
      if (viol < best_grad_viol_ * (1.0 - kInfeasibleRtol)) best_grad_viol_ = viol, since_viol_gain_ = 0;
      else ++since_viol_gain_;
      if (since_viol_gain_ >= kInfeasibleStallFactor * stall_iters && viol > o_.stall_violation) {
        stalled_ = 2;
        api_.force_stop(opt_);
        return;
      }
    }
    const double merit =
        viol <= o_.stall_violation ? f + kStallPenalty * viol : std::numeric_limits<double>::infinity();
    const double best = best_merit_;
    if (merit < best - o_.stall_rtol * std::max(std::abs(best), 1e-12) || !std::isfinite(best)) since_gain_ = 0;
    else ++since_gain_;
    if (merit < best) best_merit_ = merit, best_merit_x_ = last_x_;
    if (std::isfinite(best_merit_) && since_gain_ >= stall_iters) {
      stalled_ = 1;
      api_.force_stop(opt_);
    }
  }

  // ---- NLopt's callbacks: fill its arrays from the shared point --------------------
  static double objective(unsigned, const double* x, double* grad, void* data) {
    auto* d = static_cast<SlsqpDriver*>(data);
    const Point* p = d->at(x, grad != nullptr);
    if (!p) {
      if (grad) std::fill(grad, grad + d->n_, 0.0);
      return 0.0;
    }
    if (grad) std::copy(p->J.begin(), p->J.begin() + d->n_, grad);
    return p->y[0];
  }

  void fill(unsigned m, double* result, const double* x, double* grad, int first) {
    const Point* p = at(x, grad != nullptr);
    for (unsigned i = 0; i < m; ++i) result[i] = p ? p->y[first + i] : 0.0;
    if (grad) {
      if (p) std::copy(p->J.begin() + size_t(first) * n_, p->J.begin() + size_t(first + m) * n_, grad);
      else std::fill(grad, grad + size_t(m) * n_, 0.0);
    }
  }
  static void equalities(unsigned m, double* result, unsigned, const double* x, double* grad, void* data) {
    static_cast<SlsqpDriver*>(data)->fill(m, result, x, grad, 1);
  }
  static void inequalities(unsigned m, double* result, unsigned, const double* x, double* grad, void* data) {
    auto* d = static_cast<SlsqpDriver*>(data);
    d->fill(m, result, x, grad, 1 + d->m_eq_);
  }

  // ---- the re-check (slsqp._best_verified, slsqp._rank) -----------------------------
  struct Rank {
    int tier;
    double key;
    bool operator<(const Rank& o) const { return tier < o.tier || (tier == o.tier && key < o.key); }
  };
  Rank rank(double viol, double f) const {
    if (viol <= 0.0) return {0, f};
    return viol <= o_.stall_violation ? Rank{1, f + kStallPenalty * viol} : Rank{2, viol};
  }

  bool best_verified(const std::vector<const std::vector<double>*>& points, double& viol, double& f,
                     std::vector<double>& x_best) {
    bool found = false;
    Rank best{};
    std::vector<std::vector<double>> checked;
    for (const auto* pt : points) {
      std::vector<double> x(n_);
      for (int i = 0; i < n_; ++i) x[i] = clip((*pt)[i], i);
      bool seen = false;
      for (const auto& c : checked) seen = seen || std::memcmp(c.data(), x.data(), sizeof(double) * n_) == 0;
      if (seen) continue;  // these often coincide; each point is re-checked once
      checked.push_back(x);
      Point p;
      if (!eval(x.data(), false, p) || !finite(p)) continue;
      const double v = violation(p.y);
      const Rank r = rank(v, p.y[0]);
      if (!found || r < best) found = true, best = r, viol = v, f = p.y[0], x_best = x;
    }
    return found;
  }

  static std::string message(int code) {
    switch (code) {
      case 1: return "success";
      case 2: return "stopval reached";
      case 3: return "ftol reached";
      case 4: return "xtol reached";
      case 5: return "maxeval reached";
      case 6: return "maxtime reached";
      case kNloptFailure: return "generic failure";
      case kNloptInvalidArgs: return "invalid arguments";
      case kNloptOutOfMemory: return "out of memory";
      case kNloptRoundoffLimited: return "roundoff limited";
      case kNloptForcedStop: return "forced stop";
      default: return std::to_string(code);
    }
  }

  const NloptApi& api_;
  RowsFn rows_;
  int n_, m_eq_, m_in_;
  std::vector<double> lower_, upper_, eq_tol_, in_tol_;
  std::vector<std::string> names_;
  StopFn should_stop_;
  DriverOptions o_;
  NloptApi::Opt opt_ = nullptr;

  std::vector<double> key_;  // the last point evaluated, and its rows
  bool have_ = false;
  Point ev_;
  int n_eval_ = 0, n_grad_ = 0;
  bool has_reason_ = false;
  std::string reason_, last_error_;
  int stalled_ = 0;  // 1: converged, 2: infeasible
  std::vector<double> best_x_, best_any_x_, last_x_, best_merit_x_;
  double best_f_ = std::numeric_limits<double>::infinity();
  double best_viol_ = std::numeric_limits<double>::infinity();
  double best_merit_ = std::numeric_limits<double>::infinity();
  int since_gain_ = 0;
  double best_grad_viol_ = std::numeric_limits<double>::infinity();
  int since_viol_gain_ = 0;
  double eval_s_ = 0.0;
};

}  // namespace auv
