// Private: pseudo-arclength continuation of periodic orbits over one value λ, with bifurcation
// detection and refinement (the method is described in frc.hpp).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/frc_family.hpp"
#include "geardyn/frc.hpp"

namespace geardyn::detail {

/// One converged point: z = [u / w; λ / L] (scaled), its unit tangent, the monodromy at λ.
struct ArcPoint {
  Eigen::VectorXd z, tangent;
  Eigen::MatrixXd M;
  double lambda = 0.0;
  Eigen::VectorXd u;
  int iterations = 0;
};

class Continuation {
 public:
  /// The state's scale starts from the orbit u0 (scales()) and follows the branch.
  Continuation(Family& f, const FrcOptions& o, const Eigen::VectorXd& u0);
  /// The scale of each coordinate of u, in balanced units: one size s for the state, the largest
  /// of |angle| and |rate|/ω (ω the highest modal frequency), angles scaled by s and rates by ω·s;
  /// 1 for a rest orbit. So a rate that is small beside its angle's static part does not dominate
  /// the arclength.
  static Eigen::VectorXd scales(Family& f, const Eigen::VectorXd& u);
  /// A start: the orbit u0 at λ0, followed towards larger λ (up) or smaller.
  struct Start {
    Eigen::VectorXd u0;
    double lambda0;
    bool up;
  };
  /// Follows branches from each start in turn until each leaves [A, B], joins a branch already
  /// followed, or stops (notes say why); appends continuation and bifurcation points.
  void run(const std::vector<Start>& starts, FrcResult& out);

 private:
  struct Eval {  // G and its Jacobian at z
    Eigen::VectorXd G;
    Eigen::MatrixXd J, M;
  };
  Eval evaluate(const Eigen::VectorXd& z);
  /// Newton on [G(z) = 0, τᵀ(z − zp) = 0] from zp; false when it does not converge, or an iterate
  /// strays further than `radius` from zp (scaled units) or out of the model's valid values.
  bool correct(const Eigen::VectorXd& zp, const Eigen::VectorXd& tau, ArcPoint& p, double radius);
  /// The orbit at λ = lambda exactly, from p (the step that crossed a range end).
  bool at_lambda(const ArcPoint& p, double lambda, ArcPoint& q);
  Eigen::VectorXd tangent(const Eigen::MatrixXd& J, const Eigen::VectorXd& prev) const;
  /// The point at arclength s from p along p.tangent (corrected), or false.
  bool at_arclength(const ArcPoint& p, double s, ArcPoint& q);
  /// One branch from p (its tangent set); returns the first point past a grazing to restart from,
  /// or false when the branch ends otherwise.
  bool branch(ArcPoint p, int id, FrcResult& out, ArcPoint& restart);
  /// Bifurcations between a and b (b at arclength h from a); appends them.
  /// grazed: the impact regime changed between a and b; past is then the first orbit past it.
  void detect(const ArcPoint& a, const ArcPoint& b, double h, int id, FrcResult& out, bool& grazed, ArcPoint& past);
  /// The root of test(q) along the arclength in (0, h) by the Illinois method, pushed as a
  /// bifurcation point of `type` unless accept(M) says otherwise.
  template <class Test>
  void refine(const ArcPoint& a, double h, double fa, double fb, Test&& test, const char* type, int id, FrcResult& out,
              bool (*accept)(const Eigen::MatrixXd&) = nullptr);
  /// A grazing point between a (regime ra) and b (arclength h from a), by bisection on the regime:
  /// the last orbit before the change (at arclength s_last), the first after it, and the final
  /// bracket in λ.
  struct Graze {
    ArcPoint last, past;
    double s_last = 0.0, refinement = 0.0;
  };
  Graze refine_grazing(const ArcPoint& a, const ArcPoint& b, double h, const std::vector<ImpactRegime>& ra);
  FrcPoint describe(const ArcPoint& p, const char* kind, int id, const char* type = "");
  std::vector<ImpactRegime> regimes(const ArcPoint& p);
  /// λ of z, snapped onto the range's bounds within 1e-12 of the range (z holds λ/L, and a bound
  /// that comes back an ulp outside may be a value the model refuses: a contact ratio of 2 + ulp).
  double lambda_of(const Eigen::VectorXd& z) const;
  /// What "relative in λ" is relative to: |λ|, or the range where λ is next to 0.
  double reference(double lambda) const { return std::abs(lambda) > 1e-6 * L_ ? std::abs(lambda) : L_; }
  /// The branch (other than `id`) that z lies on: within kJoin of one of its chords, relative to
  /// the chord's length; −1 if none.
  int joins(const Eigen::VectorXd& z, int id) const;
  /// [u; λ] in the current scaled coordinates.
  Eigen::VectorXd scaled(const Eigen::VectorXd& v) const;
  void remember(int id, const ArcPoint& p);
  /// New scales from p's orbit when its scaled size left [kRescaleLow, kRescaleHigh]: p's z and
  /// tangent follow.
  void rescale(ArcPoint& p);
  std::vector<std::pair<int, Eigen::VectorXd>> visited_;  // every accepted point: branch, [u; λ]

  Family& f_;
  const FrcOptions& o_;
  Eigen::VectorXd w_;
  double L_, h0_, hmax_, tol_;
  Eigen::Index N_;
};

}  // namespace geardyn::detail
