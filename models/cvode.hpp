// CVODE (SUNDIALS 6) integration of an ODE y' = f(t, y), and of the quadrotor model with a
// held input.
//
// Inputs : an OdeSystem (size, right-hand side, optionally an analytic dense Jacobian and
//          its band widths), CvodeParams (tolerances, method, linear solver, Jacobian source).
// Outputs: y(t1) in place; an IntegrationStatus (never throws while integrating).
// Invariants: one CVODE memory, vector, matrix and linear solver per CvodeSolver, created in
//   the constructor and reused (CVodeReInit) for every interval: no allocation per call.
//   QuadrotorCvode renormalises q_WB after each interval.
#pragma once

#include <memory>
#include <string>

#include "models/quadrotor.hpp"
#include "participants/lib/base/config.hpp"

namespace vlrr::models {

struct CvodeParams {
  double rtol = 1e-8;                   // relative tolerance
  double atol = 1e-10;                  // absolute tolerance (all components)
  std::string method = "adams";         // adams | bdf (the model is not stiff: Adams takes ~half the steps)
  std::string linear_solver = "dense";  // dense | band (Newton iteration's linear solver)
  std::string jacobian = "analytic";    // analytic | finite_difference (CVODE difference quotients)
  int max_steps = 20000;                // internal steps per interval before CV_TOO_MUCH_WORK

  template <class V>
  void visit(V& v) {
    v("rtol", rtol, greater_than(0.0));
    v("atol", atol, greater_than(0.0));
    v("method", method, one_of({"adams", "bdf"}));
    v("linear_solver", linear_solver, one_of({"dense", "band"}));
    v("jacobian", jacobian, one_of({"analytic", "finite_difference"}));
    v("max_steps", max_steps, in_range(1, 1e8));
  }
};

// Outcome of one interval. On failure `message` says what CVODE reported.
struct IntegrationStatus {
  bool ok = true;
  int flag = 0;        // CVODE return flag (0 = CV_SUCCESS; CV_ILL_INPUT for input rejected up front)
  long steps = 0;      // internal CVODE steps taken in this interval
  std::string message;
  explicit operator bool() const { return ok; }
};

// An ODE for CvodeSolver. Callbacks must not throw.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int size() const = 0;
  // ydot = f(t, y). Return false if f cannot be evaluated (CVODE then stops with an error).
  virtual bool rhs(double t, const double* y, double* ydot) = 0;
  // Dense Jacobian ∂f/∂y, column-major size()×size(). Return false if not provided.
  virtual bool jacobian(double /*t*/, const double* /*y*/, double* /*jac*/) { return false; }
  // Band widths of ∂f/∂y (for the band solver): entries (i, j) with −lower <= j − i <= upper.
  virtual int upper_bandwidth() const { return size() - 1; }
  virtual int lower_bandwidth() const { return size() - 1; }
};

class CvodeSolver {
 public:
  // Throws std::invalid_argument on bad params and std::runtime_error if SUNDIALS set-up fails.
  CvodeSolver(OdeSystem& system, const CvodeParams& params);
  ~CvodeSolver();
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;

  // Integrates y from t0 to t1 (> t0) in place. On failure y is left unchanged.
  IntegrationStatus integrate(double* y, double t0, double t1);

  const CvodeParams& params() const;
  long total_steps() const;  // internal steps over the solver's life

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The paper's model under CVODE with a held input (band widths: upper 6, lower 3).
class QuadrotorCvode {
 public:
  explicit QuadrotorCvode(const VehicleParams& vehicle, const CvodeParams& params = {});
  ~QuadrotorCvode();
  QuadrotorCvode(const QuadrotorCvode&) = delete;
  QuadrotorCvode& operator=(const QuadrotorCvode&) = delete;

  // x(t + dt_s) for u held over dt_s > 0; q_WB renormalised at the end. x unchanged on failure.
  IntegrationStatus integrate(State& x, const Input& u, double dt_s);

 private:
  struct System;
  std::unique_ptr<System> system_;
  std::unique_ptr<CvodeSolver> solver_;
};

}  // namespace vlrr::models
