// von Mises fits of yaw angles. Angles are circular: samples near +pi and -pi are one
// cluster around pi, which a Gaussian on the raw angle (the thesis's approach) splits or
// misplaces at 0.
#pragma once

#include <span>

namespace placekb::learner {

struct VonMises {
  double mu = 0;     // circular mean in (-pi, pi]
  double kappa = 0;  // concentration (maximum likelihood), capped at kMaxKappa
  double r = 0;      // mean resultant length in [0, 1]
  double var = 0;    // equivalent wrapped-normal variance sigma^2 = -2 ln R
  int n = 0;
};

inline constexpr double kMaxKappa = 1e8;  // R == 1 (identical angles) would be infinite

// A1(kappa) = I1(kappa) / I0(kappa), stable for every kappa >= 0.
double bessel_ratio_a1(double kappa);
// Best & Fisher's (1981) approximation of A1^{-1}(R) (Mardia & Jupp 2000, eq. 5.3.8).
double a1inv_approx(double r);
// A1^{-1}(R): the approximation refined by Newton steps on A1(kappa) = R.
double a1inv(double r);

// Maximum-likelihood fit. Empty input gives the zero struct; a uniform spread (R ~ 0)
// gives kappa 0 and a large finite var.
VonMises fit_von_mises(std::span<const double> angles);
// fit_von_mises(angles).mu alone (no concentration: no Bessel functions). 0 when empty.
double circular_mean(std::span<const double> angles);

}  // namespace placekb::learner
