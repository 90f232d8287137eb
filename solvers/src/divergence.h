// Internal to hrad::solvers: stopping an iterative solve that diverges.
//
// The change per sweep of a convergent solve of B = E + rho F B falls by
// about the largest reflectance times form-factor sum per sweep; where that
// product reaches 1 (a face entered twice, interpenetrating surfaces, a bad
// form factor) the system gains light every bounce and the change grows
// geometrically. The hierarchical solve stops on the same test
// (hierarchy/src/solve.cpp).
#pragma once

#include <hrad/core/error.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <fmt/format.h>

#include <algorithm>
#include <string>

namespace hrad::solvers {

/// Watches a solve's change (or residual) per sweep.
class DivergenceWatch {
  public:
    /// Sweeps in a row whose change grows before the solve counts as
    /// diverging, as in the hierarchical solve.
    static constexpr int kGrowingSweeps = 12;

    /// Records the change of one more sweep; true once it has grown in each
    /// of the last kGrowingSweeps sweeps, to more than twice its smallest.
    bool diverges(double change) {
        growing_ = sweeps_ > 0 && change > last_ ? growing_ + 1 : 0;
        ++sweeps_;
        last_ = change;
        smallest_ = std::min(smallest_, change);
        return growing_ >= kGrowingSweeps && change > 2.0 * smallest_;
    }
    int growing() const { return growing_; }
    double smallest() const { return smallest_; }

  private:
    int sweeps_ = 0, growing_ = 0;
    double last_ = 0.0, smallest_ = 1e300;
};

/// The error of a diverging matrix solve: names the row of the largest
/// reflectance times form-factor sum, the gain of one bounce there.
inline Error divergenceError(const char* solver, const FormFactorMatrix& f,
                             const RadiositySystem& sys, double change, int sweep,
                             double factor) {
    std::size_t worst = 0;
    double gain = -1.0;
    for (std::size_t i = 0; i < f.n; ++i) {
        const Color r = sys.reflectance[i];
        const double g = std::max({r.x, r.y, r.z}) * f.rowSum(i);
        if (g > gain) gain = g, worst = i;
    }
    return Error(fmt::format(
        "{} diverges: the change grew in each of the last {} sweeps, to {:.3g} of the emitted "
        "power at sweep {} ({:.3g}x its smallest), so some element reflects more light than it "
        "receives; element {} has reflectance times form-factor sum {:.3g} (at least 1 gains "
        "light every bounce); look there for coincident or interpenetrating surfaces",
        solver, DivergenceWatch::kGrowingSweeps, change, sweep, factor, worst, gain));
}

}  // namespace hrad::solvers
