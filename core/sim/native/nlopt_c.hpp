// NLopt's C API (nlopt.h, 2.x), resolved at run time from the library the Python `nlopt`
// module has loaded (the locked wheel's nlopt/_nlopt.so exports it). The C++ SLSQP loop
// (slsqp_driver.hpp) and the Python reference driver (core/design/slsqp.py) therefore run
// the same NLopt build, and the extension itself still loads without NLopt.
#pragma once

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace auv {

struct NloptApi {
  using Opt = void*;  // nlopt_opt
  using Func = double (*)(unsigned n, const double* x, double* grad, void* data);
  using MFunc = void (*)(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data);

  Opt (*create)(int algorithm, unsigned n) = nullptr;
  void (*destroy)(Opt) = nullptr;
  int (*set_min_objective)(Opt, Func, void*) = nullptr;
  int (*add_equality_mconstraint)(Opt, unsigned, MFunc, void*, const double*) = nullptr;
  int (*add_inequality_mconstraint)(Opt, unsigned, MFunc, void*, const double*) = nullptr;
  int (*set_lower_bounds)(Opt, const double*) = nullptr;
  int (*set_upper_bounds)(Opt, const double*) = nullptr;
  int (*set_maxeval)(Opt, int) = nullptr;
  int (*set_maxtime)(Opt, double) = nullptr;
  int (*set_xtol_rel)(Opt, double) = nullptr;
  int (*set_ftol_rel)(Opt, double) = nullptr;
  int (*optimize)(Opt, double* x, double* opt_f) = nullptr;
  int (*force_stop)(Opt) = nullptr;
  const char* (*get_errmsg)(Opt) = nullptr;
  void (*version)(int*, int*, int*) = nullptr;

  // Every entry point from the shared library at `path`; throws std::runtime_error naming
  // the first one missing.
  static NloptApi load(const std::string& path) {
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) throw std::runtime_error("cannot load NLopt from " + path + ": " + dlerror());
    NloptApi a;
    bind(h, a.create, "nlopt_create");
    bind(h, a.destroy, "nlopt_destroy");
    bind(h, a.set_min_objective, "nlopt_set_min_objective");
    bind(h, a.add_equality_mconstraint, "nlopt_add_equality_mconstraint");
    bind(h, a.add_inequality_mconstraint, "nlopt_add_inequality_mconstraint");
    bind(h, a.set_lower_bounds, "nlopt_set_lower_bounds");
    bind(h, a.set_upper_bounds, "nlopt_set_upper_bounds");
    bind(h, a.set_maxeval, "nlopt_set_maxeval");
    bind(h, a.set_maxtime, "nlopt_set_maxtime");
    bind(h, a.set_xtol_rel, "nlopt_set_xtol_rel");
    bind(h, a.set_ftol_rel, "nlopt_set_ftol_rel");
    bind(h, a.optimize, "nlopt_optimize");
    bind(h, a.force_stop, "nlopt_force_stop");
    bind(h, a.get_errmsg, "nlopt_get_errmsg");
    bind(h, a.version, "nlopt_version");
    return a;  // the handle stays open for the process's life (the nlopt module holds it too)
  }

 private:
  template <class Fn>
  static void bind(void* h, Fn& fn, const char* name) {
    fn = reinterpret_cast<Fn>(dlsym(h, name));
    if (!fn) throw std::runtime_error(std::string("NLopt library has no ") + name);
  }
};

// NLopt's result codes (nlopt.h) that the driver distinguishes.
constexpr int kNloptFailure = -1, kNloptInvalidArgs = -2, kNloptOutOfMemory = -3, kNloptRoundoffLimited = -4,
              kNloptForcedStop = -5;

}  // namespace auv
