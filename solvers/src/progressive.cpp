// Progressive refinement shooting (Cohen, Chen, Wallace, Greenberg 1988).
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/sampling.h>
#include <hrad/core/scene_checks.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/element_geometry.h>
#include <hrad/solvers/progressive.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hrad::solvers {

nlohmann::json ProgressiveOptions::toJson() const {
    return fieldsJson(*this);
}

Color ambientTerm(const RadiositySystem& sys, std::span<const Color> unshot) {
    // Cohen et al. 1988: rho_avg = sum A_i rho_i / sum A_i, R = 1 / (1 - rho_avg),
    // ambient = R sum A_i DeltaB_i / sum A_i.
    double area = 0.0;
    Color rho(0.0), un(0.0);
    for (std::size_t i = 0; i < sys.size(); ++i) {
        area += sys.area[i];
        rho += sys.area[i] * sys.reflectance[i];
        un += sys.area[i] * unshot[i];
    }
    if (area <= 0.0) return Color(0.0);
    rho /= area;
    return un / area / (Color(1.0) - rho);
}

ProgressiveResult shootProgressive(const Scene& scene, const Visibility& vis,
                                   const UniformMesh& mesh, const ProgressiveOptions& opts,
                                   const ShotCallback& onShot, const ProgressCallback& progress) {
    if (opts.quadratureOrder < 1) throw Error("quadrature order must be at least 1");
    if (opts.shadowRays < 0) throw Error("shadow rays per pair must not be negative");
    const auto t0 = std::chrono::steady_clock::now();
    const ElementSet el = elementSet(scene, mesh);
    const RadiositySystem sys = radiositySystem(scene, mesh);
    const std::size_t n = el.size();

    ProgressiveResult res;
    res.radiosity = sys.emission;
    res.unshot = sys.emission;
    std::vector<double> unshotPower(n);  // A_i sum_c DeltaB_ic: the shooting order
    double emittedSum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        unshotPower[i] = sys.area[i] * (sys.emission[i].x + sys.emission[i].y + sys.emission[i].z);
        emittedSum += unshotPower[i];
        res.energy.emitted += sys.area[i] * sys.emission[i];
    }
    std::vector<double> ff(n);
    std::vector<std::uint8_t> evaluated(n);
    const std::uint64_t rays0 = vis.raysCast();
    int reportedPercent = 0;
    // Percent of the way from all power unshot to the tolerance, on a log scale.
    ProgressReporter report(progress, "shooting (unshot power to tolerance)", 100, "%");

    auto state = [&](double frac) {
        ShotState s;
        s.shot = res.shots;
        s.unshotFraction = frac;
        s.radiosity = res.radiosity;
        s.unshot = res.unshot;
        s.ambient = ambientTerm(sys, res.unshot);
        return s;
    };

    double smallestFrac = 1e300;
    std::size_t lastShooter = 0;
    for (;;) {
        double unshotSum = 0.0;
        std::size_t j = 0;
        for (std::size_t i = 0; i < n; ++i) {
            unshotSum += unshotPower[i];
            if (unshotPower[i] > unshotPower[j]) j = i;
        }
        const double frac = emittedSum > 0.0 ? unshotSum / emittedSum : 0.0;
        res.history.push_back(frac);
        res.unshotFraction = frac;
        // A shot passes on at most the shooter's reflected share of its
        // power, so the unshot power never grows unless an element reflects
        // more than it receives (reflectance times form-factor sum above 1).
        smallestFrac = std::min(smallestFrac, frac);
        if (frac > 2.0 * smallestFrac)
            throw Error(fmt::format(
                "progressive solve diverges: the unshot power grew to {:.3g} of the emitted "
                "power after {} shots, {:.3g}x its smallest, so some element reflects more "
                "light than it receives; the last shot was from element {} of {} (reflectance "
                "{:.3g}); look there for coincident or interpenetrating surfaces",
                frac, res.shots, frac / smallestFrac, lastShooter,
                patchSource(scene, el.patch[lastShooter]),
                std::max({sys.reflectance[lastShooter].x, sys.reflectance[lastShooter].y,
                          sys.reflectance[lastShooter].z})));
        if (progress && frac > 0.0 && opts.tolerance > 0.0 && opts.tolerance < 1.0) {
            const int percent =
                int(100.0 * std::clamp(std::log(frac) / std::log(opts.tolerance), 0.0, 1.0));
            if (percent > reportedPercent) {
                report.advance(std::uint64_t(percent - reportedPercent));
                reportedPercent = percent;
            }
        }
        if (frac < opts.tolerance || unshotPower[j] <= 0.0) {
            res.converged = true;
            break;
        }
        if (res.shots >= opts.maxShots) break;

        // The shooter's column: F_ij for every receiver i, from the receiver's
        // side, with the same quadrature and shadow-ray seeds as the matrix.
        const auto pj = el.polygon(j);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                ff[i] = 0.0;
                evaluated[i] = 0;
                if (i == j || !mayInteract(el, i, j)) continue;
                evaluated[i] = 1;
                const auto pi = el.polygon(i);
                double f = polygonFormFactor(pi, el.normal[i], pj, opts.quadratureOrder,
                                             opts.quadratureTolerance);
                if (f > 0.0 && opts.shadowRays > 0) {
                    const std::size_t lo = std::min(i, j), hi = std::max(i, j);
                    f *= weightedVisibleFraction(vis, el.polygon(lo), el.normal[lo], el.patch[lo],
                                                 el.polygon(hi), el.normal[hi], el.patch[hi],
                                                 opts.shadowRays, hashSeed(lo, hi));
                }
                ff[i] = f;
            }
        });

        lastShooter = j;
        const Color shoot = res.unshot[j];
        res.unshot[j] = Color(0.0);
        unshotPower[j] = 0.0;
        Color arrived(0.0);
        for (std::size_t i = 0; i < n; ++i) {
            res.formFactors += evaluated[i];
            if (ff[i] <= 0.0) continue;
            const Color irradiance = ff[i] * shoot;
            const Color delta = sys.reflectance[i] * irradiance;
            res.radiosity[i] += delta;
            res.unshot[i] += delta;
            unshotPower[i] = sys.area[i] * (res.unshot[i].x + res.unshot[i].y + res.unshot[i].z);
            arrived += sys.area[i] * irradiance;
            res.energy.absorbed += sys.area[i] * (Color(1.0) - sys.reflectance[i]) * irradiance;
        }
        res.energy.escaped += sys.area[j] * shoot - arrived;
        ++res.shots;
        if (onShot && opts.callbackEvery > 0 && res.shots % opts.callbackEvery == 0) {
            double s = 0.0;
            for (double p : unshotPower) s += p;
            onShot(state(emittedSum > 0.0 ? s / emittedSum : 0.0));
        }
    }

    res.ambient = ambientTerm(sys, res.unshot);
    for (std::size_t i = 0; i < n; ++i) res.energy.unshot += sys.area[i] * res.unshot[i];
    res.energy.finish();
    res.rays = vis.raysCast() - rays0;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace hrad::solvers
