#include "minimize.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <nlopt.hpp>

namespace calibrate {
namespace {

struct ShortName {
  const char* name;
  const char* nlopt;
};
constexpr ShortName kShortNames[] = {
    {"bobyqa", "LN_BOBYQA"},   {"sbplx", "LN_SBPLX"},     {"cobyla", "LN_COBYLA"}, {"neldermead", "LN_NELDERMEAD"},
    {"praxis", "LN_PRAXIS"},   {"direct_l", "GN_DIRECT_L"}, {"crs2", "GN_CRS2_LM"}, {"esch", "GN_ESCH"},
    {"isres", "GN_ISRES"},
};

}  // namespace

std::string known_algorithms() {
  std::string s;
  for (const auto& n : kShortNames) s += (s.empty() ? "" : ", ") + std::string(n.name);
  return s + " (or an NLopt name LN_* / GN_*)";
}

std::string nlopt_algorithm_name(const std::string& name) {
  for (const auto& n : kShortNames)
    if (name == n.name) return n.nlopt;
  if (nlopt_algorithm_from_string(name.c_str()) < 0) throw OptimizerError("unknown algorithm '" + name + "'; known: " + known_algorithms());
  if (name.rfind("LN_", 0) != 0 && name.rfind("GN_", 0) != 0)
    throw OptimizerError("algorithm '" + name + "' needs gradients or a sub-optimiser, which a lab run cannot give; known: " + known_algorithms());
  return name;
}

bool is_global_algorithm(const std::string& nlopt_name) { return nlopt_name.rfind("GN_", 0) == 0; }

MinimizeResult minimize(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                        const MinimizeOptions& o) {
  const std::string name = nlopt_algorithm_name(o.algorithm);
  const auto alg = static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str()));
  MinimizeResult r;
  struct Data {
    const std::function<double(const std::vector<double>&)>* f;
    int* count;
    std::exception_ptr error;
    nlopt::opt* opt;
    std::vector<double> best_x;
    double best = HUGE_VAL;
  };
  nlopt::opt opt(alg, static_cast<unsigned>(x0.size()));
  Data data{&f, &r.evaluations, nullptr, &opt, x0, HUGE_VAL};
  try {
    nlopt::srand(o.seed);
    if (!o.lower.empty()) opt.set_lower_bounds(o.lower);
    if (!o.upper.empty()) opt.set_upper_bounds(o.upper);
    if (!o.initial_step.empty()) opt.set_initial_step(o.initial_step);
    opt.set_xtol_rel(o.xtol_rel);
    if (o.xtol_abs > 0) opt.set_xtol_abs(o.xtol_abs);
    if (o.ftol_rel > 0) opt.set_ftol_rel(o.ftol_rel);
    if (o.ftol_abs > 0) opt.set_ftol_abs(o.ftol_abs);
    if (std::isfinite(o.stop_value)) opt.set_stopval(o.stop_value);
    opt.set_maxeval(o.max_evaluations);
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* d) {
          auto* p = static_cast<Data*>(d);
          ++*p->count;
          try {
            const double v = (*p->f)(x);
            if (v < p->best) {
              p->best = v;
              p->best_x = x;
            }
            return v;
          } catch (...) {
            p->error = std::current_exception();
            p->opt->force_stop();
            return HUGE_VAL;
          }
        },
        &data);
    double value = 0.0;
    std::vector<double> x = x0;
    const nlopt::result res = opt.optimize(x, value);
    r.x = x;
    r.value = value;
    r.status = nlopt_result_to_string(static_cast<nlopt_result>(res));
  } catch (const nlopt::roundoff_limited&) {
    r.status = "ROUNDOFF_LIMITED";
  } catch (const nlopt::forced_stop&) {
    if (!data.error) throw OptimizerError("NLopt " + name + ": forced stop");
  } catch (const std::invalid_argument& e) {
    throw OptimizerError("NLopt " + name + ": invalid arguments (" + e.what() + ")");
  } catch (const std::bad_alloc&) {
    throw OptimizerError("NLopt " + name + ": out of memory");
  } catch (const std::runtime_error& e) {
    if (!data.error) throw OptimizerError("NLopt " + name + ": " + e.what());
  }
  if (data.error) std::rethrow_exception(data.error);
  // the best point evaluated (NLopt's own report, except after a roundoff-limited end)
  if (r.x.empty() || data.best < r.value) {
    r.x = data.best_x;
    r.value = data.best;
  }
  return r;
}

}  // namespace calibrate
