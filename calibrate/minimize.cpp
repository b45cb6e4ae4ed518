#include "minimize.h"

#include <nlopt.hpp>

namespace calibrate {

MinimizeResult minimize(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                        const MinimizeOptions& o) {
  const int code = nlopt_algorithm_from_string(o.algorithm.c_str());
  if (code < 0) throw OptimizerError("unknown NLopt algorithm '" + o.algorithm + "'");
  const auto alg = static_cast<nlopt::algorithm>(code);
  MinimizeResult r;
  try {
    nlopt::opt opt(alg, static_cast<unsigned>(x0.size()));
    if (!o.lower.empty()) opt.set_lower_bounds(o.lower);
    if (!o.upper.empty()) opt.set_upper_bounds(o.upper);
    opt.set_xtol_rel(o.xtol_rel);
    if (o.ftol_rel > 0) opt.set_ftol_rel(o.ftol_rel);
    opt.set_maxeval(o.max_evaluations);
    struct Data {
      const std::function<double(const std::vector<double>&)>* f;
      int* count;
    } data{&f, &r.evaluations};
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* d) {
          auto* p = static_cast<Data*>(d);
          ++*p->count;
          return (*p->f)(x);
        },
        &data);
    double value = 0.0;
    const nlopt::result res = opt.optimize(x0, value);
    r.x = x0;
    r.value = value;
    r.status = nlopt_result_to_string(static_cast<nlopt_result>(res));
  } catch (const nlopt::roundoff_limited&) {
    r.x = x0;
    r.status = "ROUNDOFF_LIMITED";
  } catch (const std::invalid_argument& e) {
    throw OptimizerError("NLopt " + o.algorithm + ": invalid arguments (" + e.what() + ")");
  } catch (const std::bad_alloc&) {
    throw OptimizerError("NLopt " + o.algorithm + ": out of memory");
  } catch (const nlopt::forced_stop&) {
    throw OptimizerError("NLopt " + o.algorithm + ": forced stop");
  }
  return r;
}

}  // namespace calibrate
