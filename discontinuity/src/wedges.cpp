// D1/D2 discontinuities: VE and EV wedges between an emitter and occluder
// silhouette features, traced onto the receivers with a 1D visibility sweep in
// the wedge plane (Heckbert 1992, section 3.2; Lischinski et al. 1992,
// section 3.2; Teller 1992 for the silhouette conditions).
//
// Both kinds of wedge are a pencil of lines through a centre C, parameterised
// by mu in [0, 1] with direction D(mu) = D0 + mu (D1 - D0):
//   VE (emitter vertex v, occluder edge ab): C = v, D0 = a - v, D1 = b - v;
//      the source is C, the feature is the segment ab.
//   EV (emitter edge pq, occluder vertex w): C = w, D0 = w - p, D1 = w - q;
//      the source is the segment pq (behind C), the feature is C.
// A line of the pencil is a visual event if nothing blocks it between the
// source and the feature; its trace is the first surface it meets beyond
// the feature.
#include "discontinuity_impl.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace hrad::dm {

namespace {

/// A luminaire's D2 events inside its penumbra (VE and EV planes that cut
/// the luminaire: of a tessellated sphere lamp, one per outline corner and
/// edge, a fan between the two extremal events of an occluder feature) are
/// kept only where they lie at least this far, relative to the scene
/// diameter, from their neighbouring events on the receiver, estimated as
/// the luminaire's edge length at the event times the distance beyond the
/// occluder feature over the distance from the luminaire. Closer, the
/// radiance between them is smooth below the element resolution: this is
/// about the side of the hierarchy's smallest element,
/// sqrt(HierarchicalOptions::minAreaRelative) = sqrt(2e-6). The extremal
/// events (planes touching the luminaire: the outer edges of penumbra and
/// umbra), D1 events and single emitter patches are not affected. The
/// segments dropped count as DiscontinuityStats::segmentsSkipped.
constexpr double kLuminaireResolution = 1.4e-3;

struct Wedge {
    bool ve = true;
    Vec3 C{0.0}, D0{0.0}, D1{0.0};
    int emitter = -1, occluder = -1;
    int featureA = -1, featureB = -1;
    /// Feature keys of the lines bounding the wedge (mu = 0 along D0, mu = 1
    /// along D1): a line through an emitter vertex and an occluder vertex,
    /// -1 where a bound is not such a line.
    std::int64_t key0 = -1, key1 = -1;
    int order = 2;
    double significance = 0.0;
    /// A luminaire's event inside its penumbra (the plane cuts the
    /// luminaire): the largest distance at the source to the neighbouring
    /// events (the luminaire edges at the apex vertex, or the apex edge);
    /// its segments are kept only where that spacing, carried to the
    /// receiver, reaches the tracer's resolution. 0: always kept.
    double eventSpacing = 0.0;
    std::vector<int> exclude;  ///< emitter and the faces at the feature
    std::vector<Vec3> hull;    ///< points whose box bounds the wedge inside the scene
};

/// A candidate polygon's intersection with the wedge plane, in wedge 2D
/// coordinates (origin C), with its 3D end points.
struct Trace {
    int patch;
    Vec3 s0, s1;
    Vec2 x0, x1;
    double mu0, mu1;  ///< mu range of the part beyond the feature (mu0 < mu1)
    double t0, t1;    ///< the same part as parameters on s0 -> s1
    bool receives;    ///< faces the source (one-sided receivers)
};

/// Intersection of a convex polygon with the plane dot(n, x - c) = 0 as a
/// segment; false if it misses or degenerates to a point.
bool planeSection(const Patch& p, Vec3 c, Vec3 n, double tol, Vec3& s0, Vec3& s1, bool& coplanar) {
    const std::size_t k = p.vertices.size();
    double h[64];
    std::vector<double> hv;
    double* hp = h;
    if (k > 64) {
        hv.resize(k);
        hp = hv.data();
    }
    bool above = false, below = false;
    for (std::size_t m = 0; m < k; ++m) {
        hp[m] = glm::dot(n, p.vertices[m] - c);
        above |= hp[m] > tol;
        below |= hp[m] < -tol;
    }
    coplanar = !above && !below;
    if (coplanar) return false;
    const Vec3 dir = glm::cross(n, p.frame.n);
    double tmin = kInf, tmax = -kInf;
    int count = 0;
    auto take = [&](Vec3 x) {
        const double t = glm::dot(x, dir);
        ++count;
        if (t < tmin) tmin = t, s0 = x;
        if (t > tmax) tmax = t, s1 = x;
    };
    for (std::size_t m = 0; m < k; ++m) {
        const std::size_t q = (m + 1) % k;
        if (std::abs(hp[m]) <= tol) take(p.vertices[m]);
        if ((hp[m] > tol && hp[q] < -tol) || (hp[m] < -tol && hp[q] > tol))
            take(p.vertices[m] + (hp[m] / (hp[m] - hp[q])) * (p.vertices[q] - p.vertices[m]));
    }
    return count >= 2 && glm::length(s1 - s0) > tol;
}

class WedgeTracer {
  public:
    /// `sceneBox` is scene.bounds(), computed once by the caller: a tracer
    /// is made per chunk of features, and the box costs a pass over every
    /// patch.
    /// `resolution` is the spacing below which a luminaire's inner events
    /// are dropped (Wedge::eventSpacing).
    WedgeTracer(const Scene& scene, const PatchBvh& bvh, const Bounds3& sceneBox, double tol,
                bool exhaustive, double resolution, std::vector<DiscontinuitySegment>& out,
                DiscontinuityStats& stats)
        : scene_(scene),
          bvh_(bvh),
          tol_(tol),
          exhaustive_(exhaustive),
          resolution_(resolution),
          out_(out),
          stats_(stats),
          sceneBox_(sceneBox) {}

    void trace(Wedge& w) {
        ++stats_.wedgesBuilt;
        (w.ve ? stats_.wedgesVE : stats_.wedgesEV)++;
        // Wedge 2D frame: e1 along D0, normal so that cross(d0, d1) > 0.
        const Vec3 nw = glm::normalize(glm::cross(w.D0, w.D1));
        const Vec3 e1 = glm::normalize(w.D0);
        const Vec3 e2 = glm::cross(nw, e1);
        auto to2 = [&](Vec3 x) {
            const Vec3 d = x - w.C;
            return Vec2(glm::dot(d, e1), glm::dot(d, e2));
        };
        d0_ = Vec2(glm::length(w.D0), 0.0);
        d1_ = Vec2(glm::dot(w.D1, e1), glm::dot(w.D1, e2));
        const Vec2 g = d1_ - d0_;
        m_ = glm::normalize(Vec2(g.y, -g.x));
        if (glm::dot(m_, d0_) < 0) m_ = -m_;
        const double sf = glm::dot(m_, d0_);
        sigmaSource_ = w.ve ? 0.0 : -sf;
        sigmaFeature_ = w.ve ? sf : 0.0;

        // Candidates: boxes overlapping the wedge's box, meeting its plane and
        // reaching into the pencil's cone (a VE wedge's lines start at C; an
        // EV wedge's run from the source behind C to beyond it). The box of a
        // long, narrow wedge holds far more of a large scene than the wedge.
        Bounds3 box;
        for (const Vec3& p : w.hull) box.extend(p);
        box.lo = glm::max(box.lo, sceneBox_.lo) - Vec3(tol_);
        box.hi = glm::min(box.hi, sceneBox_.hi) + Vec3(tol_);
        const Vec3 n0 = glm::normalize(glm::cross(nw, w.D0));  // inner side of the line along D0
        const Vec3 n1 = glm::normalize(glm::cross(w.D1, nw));  // inner side of the line along D1
        auto inCone = [&](const Bounds3& b, double dir) {
            const Vec3 c = b.center() - w.C, h = 0.5 * (b.hi - b.lo);
            auto reaches = [&](Vec3 n) {
                return dir * glm::dot(n, c) + std::abs(n.x) * h.x + std::abs(n.y) * h.y +
                           std::abs(n.z) * h.z >=
                       -tol_;
            };
            return reaches(n0) && reaches(n1);
        };
        std::vector<int> cands;
        stats_.candidatesCulled += bvh_.query(
            [&](const Bounds3& b) {
                return b.overlaps(box) && boxTouchesPlane(b, w.C, nw, tol_) &&
                       (exhaustive_ || inCone(b, 1.0) || (!w.ve && inCone(b, -1.0)));
            },
            [&](int p) {
                if (std::find(w.exclude.begin(), w.exclude.end(), p) == w.exclude.end())
                    cands.push_back(p);
            });

        std::vector<Trace> front;
        std::vector<std::pair<double, double>> blocked;
        for (int p : cands) {
            ++stats_.candidatesTested;
            Vec3 s0(0.0), s1(0.0);
            bool coplanar = false;
            if (!planeSection(scene_.patches[p], w.C, nw, tol_, s0, s1, coplanar)) {
                if (coplanar) ++stats_.coplanarSkipped;
                continue;
            }
            const Vec2 x0 = to2(s0), x1 = to2(s1);
            // Between source and feature: blocks the lines it crosses.
            double b0 = 0, b1 = 1;
            if (clipBetween(x0, x1, b0, b1)) {
                const double ma = muOf(x0 + b0 * (x1 - x0), !w.ve);
                const double mb = muOf(x0 + b1 * (x1 - x0), !w.ve);
                blocked.emplace_back(std::min(ma, mb), std::max(ma, mb));
            }
            double t0 = 0, t1 = 1;
            if (!clipBeyond(x0, x1, t0, t1)) continue;
            Trace tr{p, s0, s1, x0, x1, 0, 0, t0, t1, true};
            tr.mu0 = muOf(x0 + t0 * (x1 - x0), false);
            tr.mu1 = muOf(x0 + t1 * (x1 - x0), false);
            if (tr.mu0 > tr.mu1) std::swap(tr.mu0, tr.mu1);
            if (tr.mu1 - tr.mu0 <= 1e-12) continue;  // seen edge-on along one line
            const Patch& rp = scene_.patches[p];
            const bool twoSided = scene_.material(rp).twoSided;
            if (w.ve) {
                tr.receives = twoSided || rp.frame.height(w.C) > tol_;
            } else {
                const Vec3 pp = w.C - w.D0, qq = w.C - w.D1;
                tr.receives = twoSided || std::max(rp.frame.height(pp), rp.frame.height(qq)) > tol_;
            }
            front.push_back(tr);
        }

        // Breakpoints of the lower envelope (nearest trace along each line).
        // Those of hidden traces stay: a run of one winner then starts and
        // ends at the same breakpoints as in a sweep of every trace.
        std::vector<double> mus{0.0, 1.0};
        const std::size_t traced = front.size();
        if (!exhaustive_) dropHidden(front, blocked, mus);
        stats_.tracesSwept += std::int64_t(front.size());
        stats_.tracesHidden += std::int64_t(traced - front.size());
        for (const auto& [a, b] : blocked) mus.push_back(a), mus.push_back(b);
        for (const Trace& t : front) mus.push_back(t.mu0), mus.push_back(t.mu1);
        for (std::size_t i = 0; i < front.size(); ++i)
            for (std::size_t j = i + 1; j < front.size(); ++j) {
                double mu;
                if (crossingMu(front[i], front[j], mu)) mus.push_back(mu);
            }
        std::sort(mus.begin(), mus.end());
        int emitted = 0;
        int curWinner = -1;
        double curA = 0, curB = 0;
        auto flush = [&] {
            if (curWinner >= 0 && front[curWinner].receives)
                emitted += emit(w, front[curWinner], curA, curB);
            curWinner = -1;
        };
        for (std::size_t i = 0; i + 1 < mus.size(); ++i) {
            const double a = std::clamp(mus[i], 0.0, 1.0), b = std::clamp(mus[i + 1], 0.0, 1.0);
            if (b - a <= 1e-12) continue;
            const double mid = 0.5 * (a + b);
            int winner = -1;
            bool isBlocked = false;
            for (const auto& [ba, bb] : blocked)
                if (ba < mid && mid < bb) isBlocked = true;
            if (!isBlocked) {
                double best = kInf;
                const Vec2 D = d0_ + mid * (d1_ - d0_);
                for (std::size_t k = 0; k < front.size(); ++k) {
                    const Trace& t = front[k];
                    if (!(t.mu0 < mid && mid < t.mu1)) continue;
                    const double lam = glm::dot(pointAt(t, D), D);
                    if (lam < best) best = lam, winner = int(k);
                }
            }
            if (winner != curWinner) {
                flush();
                curWinner = winner;
                curA = a;
            }
            curB = b;
        }
        flush();
        if (emitted == 0) ++stats_.wedgesEmpty;
    }

  private:
    /// Removes the traces that no line of the pencil sees first: along each
    /// line a trace lies farther from C than some other trace, or the line is
    /// blocked before the feature. Along a line from C the depth order of the
    /// sweep is the order of distance from C, so a trace is hidden where
    /// kept traces at most R from C cover its lines and its nearest point is
    /// beyond R. Visited nearest first, a kept trace covers its mu range up
    /// to its farthest point. Only traces that win nowhere leave, so the
    /// sweep's result is unchanged, at a cost that follows the traces seen
    /// instead of all those the wedge's plane cuts beyond the feature. The
    /// mu ends of the traces removed go to `hiddenEnds`.
    void dropHidden(std::vector<Trace>& front,
                    const std::vector<std::pair<double, double>>& blocked,
                    std::vector<double>& hiddenEnds) {
        if (front.size() < 2) return;
        const std::size_t n = front.size();
        std::vector<double> rmin(n), rmax(n);
        for (std::size_t i = 0; i < n; ++i) {
            const Trace& t = front[i];
            const Vec2 p = t.x0 + t.t0 * (t.x1 - t.x0), q = t.x0 + t.t1 * (t.x1 - t.x0);
            const Vec2 d = q - p;
            const double dd = glm::dot(d, d);
            const double u = dd > 0.0 ? std::clamp(-glm::dot(p, d) / dd, 0.0, 1.0) : 0.0;
            rmin[i] = glm::length(p + u * d);
            rmax[i] = std::max(glm::length(p), glm::length(q));
        }
        std::vector<std::size_t> order(n);
        for (std::size_t i = 0; i < n; ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return rmin[a] < rmin[b]; });
        // Covered mu intervals, disjoint and sorted, each with the largest
        // distance from C at which a kept trace (or a blocker: -inf) lies there.
        struct Piece {
            double a, b, r;
        };
        std::vector<Piece> cover, next;
        auto add = [&](double a, double b, double r) {
            if (!(a < b)) return;
            next.clear();
            double at = a;  // start of the part of [a, b] not yet passed
            for (const Piece& p : cover) {
                if (p.b <= a || p.a >= b) {
                    if (p.a >= b && at < b) next.push_back({at, b, r}), at = b;
                    next.push_back(p);
                    continue;
                }
                if (p.a < a) next.push_back({p.a, a, p.r});
                if (at < p.a) next.push_back({at, p.a, r});
                next.push_back({std::max(p.a, a), std::min(p.b, b), std::min(p.r, r)});
                at = std::min(p.b, b);
                if (p.b > b) next.push_back({b, p.b, p.r});
            }
            if (at < b) next.push_back({at, b, r});
            cover.swap(next);
        };
        auto hidden = [&](double a, double b, double r) {
            double at = a;
            for (const Piece& p : cover) {
                if (p.b <= at) continue;
                if (p.a > at || !(p.r + tol_ < r)) return false;
                at = p.b;
                if (at >= b) return true;
            }
            return false;
        };
        for (const auto& [a, b] : blocked) add(a, b, -kInf);
        std::vector<char> keep(n, 0);
        for (std::size_t i : order) {
            const Trace& t = front[i];
            if (hidden(t.mu0, t.mu1, rmin[i])) continue;
            keep[i] = 1;
            add(t.mu0, t.mu1, rmax[i]);
        }
        std::size_t m = 0;
        for (std::size_t i = 0; i < n; ++i)
            if (keep[i])
                front[m++] = front[i];
            else
                hiddenEnds.push_back(front[i].mu0), hiddenEnds.push_back(front[i].mu1);
        front.resize(m);
    }

    /// mu of the line through point x (2D, origin C); `back` for points behind
    /// C (the EV source side).
    double muOf(Vec2 x, bool back) const {
        const Vec2 r = back ? -x : x;
        const double c0 = cross2(d0_, r), c1 = cross2(d1_, r);
        const double den = c0 - c1;
        if (!(std::abs(den) > 0)) return 0.0;
        return std::clamp(c0 / den, 0.0, 1.0);
    }

    /// Clip to the region beyond the feature inside the front cone. Whether
    /// anything is there is decided with a margin of tol beyond the feature
    /// (a receiver touching the feature, as the floor under a block's edge,
    /// gets no trace); the part returned starts at the feature itself.
    bool clipBeyond(Vec2 x0, Vec2 x1, double& t0, double& t1) const {
        if (!(clipParam(cross2(d0_, x0), cross2(d0_, x1), t0, t1) &&
              clipParam(cross2(x0, d1_), cross2(x1, d1_), t0, t1)))
            return false;
        double u0 = t0, u1 = t1;
        if (!clipParam(glm::dot(m_, x0) - sigmaFeature_ - tol_,
                       glm::dot(m_, x1) - sigmaFeature_ - tol_, u0, u1) ||
            (u1 - u0) * glm::length(x1 - x0) <= tol_)
            return false;
        return clipParam(glm::dot(m_, x0) - sigmaFeature_, glm::dot(m_, x1) - sigmaFeature_, t0,
                         t1);
    }

    /// Clip to the open region between source and feature (the triangle v, a, b
    /// of a VE wedge; p, q, w of an EV wedge), shrunk by the tolerance.
    bool clipBetween(Vec2 x0, Vec2 x1, double& t0, double& t1) const {
        const bool back = sigmaSource_ < 0;  // EV: the source lies in the back cone
        const Vec2 y0 = back ? -x0 : x0, y1 = back ? -x1 : x1;
        return clipParam(cross2(d0_, y0), cross2(d0_, y1), t0, t1) &&
               clipParam(cross2(y0, d1_), cross2(y1, d1_), t0, t1) &&
               clipParam(glm::dot(m_, x0) - sigmaSource_ - tol_,
                         glm::dot(m_, x1) - sigmaSource_ - tol_, t0, t1) &&
               clipParam(sigmaFeature_ - tol_ - glm::dot(m_, x0),
                         sigmaFeature_ - tol_ - glm::dot(m_, x1), t0, t1) &&
               (t1 - t0) * glm::length(x1 - x0) > tol_;
    }

    /// Parameter on the trace's segment where the line with direction D meets it.
    static double paramAt(const Trace& t, Vec2 D) {
        const double den = cross2(D, t.x1 - t.x0);
        if (!(std::abs(den) > 0)) return 0.5 * (t.t0 + t.t1);
        return std::clamp(-cross2(D, t.x0) / den, t.t0, t.t1);
    }
    static Vec2 pointAt(const Trace& t, Vec2 D) {
        const double u = paramAt(t, D);
        return t.x0 + u * (t.x1 - t.x0);
    }

    bool crossingMu(const Trace& a, const Trace& b, double& mu) const {
        if (a.mu1 <= b.mu0 || b.mu1 <= a.mu0) return false;
        const Vec2 p = a.x0 + a.t0 * (a.x1 - a.x0), r = (a.t1 - a.t0) * (a.x1 - a.x0);
        const Vec2 q = b.x0 + b.t0 * (b.x1 - b.x0), s = (b.t1 - b.t0) * (b.x1 - b.x0);
        const double den = cross2(r, s);
        if (std::abs(den) <= 1e-300) return false;
        const double u = cross2(q - p, s) / den, v = cross2(q - p, r) / den;
        if (u <= 0 || u >= 1 || v <= 0 || v >= 1) return false;
        mu = muOf(p + u * r, false);
        return true;
    }

    int emit(const Wedge& w, const Trace& t, double muA, double muB) {
        const double ua = paramAt(t, d0_ + muA * (d1_ - d0_));
        const double ub = paramAt(t, d0_ + muB * (d1_ - d0_));
        const Vec3 a3 = t.s0 + ua * (t.s1 - t.s0), b3 = t.s0 + ub * (t.s1 - t.s0);
        if (glm::length(b3 - a3) <= tol_) {
            ++stats_.segmentsSkipped;
            return 0;
        }
        if (w.eventSpacing > 0.0) {
            // Neighbouring events through the same feature diverge from it
            // as the distance beyond the feature over the distance from the
            // source: at the receiver they lie eventSpacing times that apart.
            const double span = sigmaFeature_ - sigmaSource_;
            auto beyond = [&](double u) {
                return glm::dot(m_, t.x0 + u * (t.x1 - t.x0)) - sigmaFeature_;
            };
            if (w.eventSpacing * std::max(beyond(ua), beyond(ub)) < resolution_ * span) {
                ++stats_.segmentsSkipped;
                return 0;
            }
        }
        const Patch& rp = scene_.patches[t.patch];
        DiscontinuitySegment seg;
        seg.patch = t.patch;
        seg.a3 = a3;
        seg.b3 = b3;
        seg.a = rp.frame.toLocal(a3);
        seg.b = rp.frame.toLocal(b3);
        seg.order = w.order;
        seg.emitter = w.emitter;
        seg.occluder = w.occluder;
        seg.featureA = w.featureA;
        seg.featureB = w.featureB;
        // An end on a bounding line is that line's first visible hit here.
        seg.keyA = muA <= 0.0 ? w.key0 : (muA >= 1.0 ? w.key1 : -1);
        seg.keyB = muB >= 1.0 ? w.key1 : (muB <= 0.0 ? w.key0 : -1);
        seg.kind = w.ve ? DiscontinuitySegment::VE : DiscontinuitySegment::EV;
        seg.significance = w.significance;
        out_.push_back(seg);
        return 1;
    }

    const Scene& scene_;
    const PatchBvh& bvh_;
    double tol_;
    bool exhaustive_;
    double resolution_;
    std::vector<DiscontinuitySegment>& out_;
    DiscontinuityStats& stats_;
    Bounds3 sceneBox_;
    Vec2 d0_{0.0}, d1_{0.0}, m_{0.0};
    double sigmaSource_ = 0, sigmaFeature_ = 0;
};

/// Visits the features 0 .. nf - 1 in chunks, traced in parallel, each
/// chunk into its own list; the lists are then appended in feature order,
/// so that every patch receives its segments in the order of a serial
/// trace, for any thread count.
template <class Visit>
void traceFeatures(const Scene& scene, const PatchBvh& bvh, const Bounds3& sceneBox, double tol,
                   const DiscontinuityOptions& options, std::size_t nf,
                   std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                   DiscontinuityStats& stats, ProgressReporter& report, Visit&& visit) {
    struct Chunk {
        std::vector<DiscontinuitySegment> segments;
        DiscontinuityStats stats;
    };
    constexpr std::size_t kChunk = 256;
    std::vector<Chunk> chunks((nf + kChunk - 1) / kChunk);
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        Chunk& ch = chunks[c];
        WedgeTracer tracer(scene, bvh, sceneBox, tol, options.exhaustiveTrace,
                           kLuminaireResolution * sceneBox.diagonal(), ch.segments,
                           ch.stats);
        const std::size_t f0 = c * kChunk, f1 = std::min(nf, f0 + kChunk);
        for (std::size_t f = f0; f < f1; ++f) visit(f, tracer, ch.stats);
        report.advance(f1 - f0);
    });
    for (Chunk& ch : chunks) {
        for (DiscontinuitySegment& seg : ch.segments) perPatch[seg.patch].push_back(std::move(seg));
        const DiscontinuityStats& a = ch.stats;
        stats.wedgesBuilt += a.wedgesBuilt;
        stats.wedgesVE += a.wedgesVE;
        stats.wedgesEV += a.wedgesEV;
        stats.wedgesCulled += a.wedgesCulled;
        stats.wedgesDegenerate += a.wedgesDegenerate;
        stats.wedgesEmpty += a.wedgesEmpty;
        stats.candidatesTested += a.candidatesTested;
        stats.candidatesCulled += a.candidatesCulled;
        stats.tracesSwept += a.tracesSwept;
        stats.tracesHidden += a.tracesHidden;
        stats.segmentsSkipped += a.segmentsSkipped;
        stats.coplanarSkipped += a.coplanarSkipped;
        stats.featuresUnselected += a.featuresUnselected;
    }
}

/// How the edges at occluder vertex `vi` (over its `faces`) lie against the
/// plane through x with unit normal n: how many end on its positive and
/// negative side and within `tol` of it, and the longest of them. An EV
/// wedge through a vertex whose edges lie on both sides is no silhouette.
struct VertexSides {
    int pos = 0, neg = 0, on = 0;
    double longest = 0;
};

VertexSides vertexSides(const SceneTopology& topo, const std::vector<int>& faces, int vi, Vec3 x,
                        Vec3 n, double tol) {
    VertexSides r;
    for (int f : faces) {
        const auto& pv = topo.patchVertex[std::size_t(f)];
        const std::size_t m = pv.size();
        for (std::size_t c = 0; c < m; ++c) {
            if (pv[c] != vi) continue;
            for (int nb : {pv[(c + 1) % m], pv[(c + m - 1) % m]}) {
                const Vec3 y = topo.position[std::size_t(nb)];
                r.longest = std::max(r.longest, glm::length(y - x));
                const double s = glm::dot(n, y - x);
                if (std::abs(s) <= tol)
                    ++r.on;
                else
                    (s > 0 ? r.pos : r.neg)++;
            }
        }
    }
    return r;
}

/// The unit normal of the VE wedge plane through emitter vertex v and
/// occluder edge ab (`edge`, its faces), if it is a silhouette seen from v:
/// the plane well defined, no face at the edge lying in it, and both faces
/// of a two-face edge on the same side of it (the plane supports the
/// occluder along the edge; one face faces v, one faces away). Counts a
/// refused wedge in `stats`.
std::optional<Vec3> veWedgePlane(const Scene& scene, const SceneTopology::Edge& edge, Vec3 v,
                                 Vec3 a, Vec3 b, double tol, DiscontinuityStats& stats) {
    const Vec3 nrm = glm::cross(a - v, b - v);
    const double len = glm::length(nrm);
    if (len <= 1e-12 * glm::length(a - v) * glm::length(b - v)) {
        ++stats.wedgesDegenerate;
        return std::nullopt;
    }
    const Vec3 n = nrm / len;
    bool edgeOn = false;
    int pos = 0, neg = 0;
    for (int f : edge.faces) {
        const double s = glm::dot(n, scene.patches[std::size_t(f)].centroid - v);
        if (std::abs(s) <= tol) edgeOn = true;
        (s > 0 ? pos : neg)++;
    }
    if (edgeOn) {
        ++stats.wedgesDegenerate;
        return std::nullopt;
    }
    if (edge.faces.size() == 2 && pos > 0 && neg > 0) {
        ++stats.wedgesCulled;
        return std::nullopt;
    }
    return n;
}

/// The EV wedge through emitter edge pq and occluder vertex `vi` (at x, its
/// faces `faces`), shared by single emitters and luminaires: the plane
/// (p, q, x) must be well defined and support the occluder locally (all
/// edges at the vertex on one side of it, the longest at least `minEdge`).
/// Counts a refused wedge in `stats` and returns nothing; otherwise the
/// wedge's geometry, occluder, occluder vertex, order (D1 where an occluder
/// edge at the vertex lies in the plane), the faces at the vertex to exclude
/// and the hull, for the caller to complete with its emitter's fields.
std::optional<Wedge> evWedgeGeometry(const SceneTopology& topo, const std::vector<int>& faces,
                                     std::size_t vi, Vec3 x, Vec3 p, Vec3 q, double far,
                                     double minEdge, double tol, DiscontinuityStats& stats) {
    const Vec3 nrm = glm::cross(q - p, x - p);
    const double len = glm::length(nrm);
    if (len <= 1e-12 * glm::length(q - p) * glm::length(x - p)) {
        ++stats.wedgesDegenerate;
        return std::nullopt;
    }
    const Vec3 n = nrm / len;
    const auto [pos, neg, on, longest] = vertexSides(topo, faces, int(vi), x, n, tol);
    if ((pos > 0 && neg > 0) || longest < minEdge) {
        ++stats.wedgesCulled;
        return std::nullopt;
    }
    if (pos == 0 && neg == 0) {
        ++stats.wedgesDegenerate;
        return std::nullopt;
    }
    Wedge w;
    w.ve = false;
    w.C = x;
    w.D0 = x - p;
    w.D1 = x - q;
    w.occluder = faces.front();
    w.featureB = int(vi);
    w.order = on > 0 ? 1 : 2;  // an occluder edge at the vertex coplanar with pq
    w.exclude = faces;
    w.hull = {p, q, x, x + far * glm::normalize(x - p), x + far * glm::normalize(x - q)};
    return w;
}

}  // namespace

void traceEmitterWedges(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh,
                        int emitter, int emitterIndex, const FeatureEmitters& selection,
                        const DiscontinuityOptions& options, double tol,
                        std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                        DiscontinuityStats& stats, ProgressReporter& report) {
    const Patch& L = scene.patches[emitter];
    const std::size_t nl = L.vertices.size();
    const double power = luminance(scene.exitance(emitter)) * L.area;
    const double minEdge = options.minOccluderEdge * scene.diameter();
    const Bounds3 sceneBox = scene.bounds();
    const double far = 2.0 * sceneBox.diagonal();  // beyond every receiver
    const auto nv = std::int64_t(topo.position.size());
    auto lineKey = [nv](int emitterVertex, int occluderVertex) {
        return std::int64_t(emitterVertex) * nv + occluderVertex;
    };
    auto onEmitter = [&](const std::vector<int>& faces) {
        return std::find(faces.begin(), faces.end(), emitter) != faces.end();
    };

    // VE wedges: emitter vertex v, occluder edge e silhouette as seen from v.
    auto veWedge = [&](std::size_t k, std::size_t e, WedgeTracer& tracer,
                       DiscontinuityStats& stats) {
        const Vec3 v = L.vertices[k];
        const Vec3 vPrev = L.vertices[(k + nl - 1) % nl], vNext = L.vertices[(k + 1) % nl];
        {
            const auto& edge = topo.edges[e];
            if (onEmitter(edge.faces)) return;
            Vec3 a = topo.position[edge.v0], b = topo.position[edge.v1];
            double ha = L.frame.height(a), hb = L.frame.height(b);
            if ((ha <= tol && hb <= tol) || glm::length(b - a) < minEdge) {
                ++stats.wedgesCulled;
                return;
            }
            // Only the part in front of the emitter casts a wedge.
            const bool aClipped = ha < tol, bClipped = hb < tol;
            if (ha < tol) a = a + ((tol - ha) / (hb - ha)) * (b - a), ha = tol;
            if (hb < tol) b = b + ((tol - hb) / (ha - hb)) * (a - b), hb = tol;
            if (glm::length(b - a) <= tol) {
                ++stats.wedgesDegenerate;
                return;
            }
            const std::optional<Vec3> plane = veWedgePlane(scene, edge, v, a, b, tol, stats);
            if (!plane) return;
            const Vec3 n = *plane;
            Wedge w;
            w.ve = true;
            w.C = v;
            w.D0 = a - v;
            w.D1 = b - v;
            w.emitter = emitter;
            w.occluder = edge.faces.front();
            w.featureA = topo.patchVertex[emitter][k];
            w.featureB = int(e);
            if (!aClipped) w.key0 = lineKey(w.featureA, edge.v0);
            if (!bClipped) w.key1 = lineKey(w.featureA, edge.v1);
            // D1 where an emitter edge at v lies in the wedge plane (Heckbert 1992).
            const bool coplanar =
                std::abs(glm::dot(n, vPrev - v)) <= tol || std::abs(glm::dot(n, vNext - v)) <= tol;
            w.order = coplanar ? 1 : 2;
            w.significance = power;
            w.exclude = edge.faces;
            w.exclude.push_back(emitter);
            w.hull = {v, a, b, a + far * glm::normalize(a - v), b + far * glm::normalize(b - v)};
            tracer.trace(w);
        }
    };

    // EV wedges: emitter edge pq, occluder vertex w where the plane (p, q, w)
    // supports the occluder locally.
    auto evWedge = [&](std::size_t k, std::size_t vi, WedgeTracer& tracer,
                       DiscontinuityStats& stats) {
        const Vec3 p = L.vertices[k], q = L.vertices[(k + 1) % nl];
        {
            const auto& faces = topo.vertexFaces[vi];
            if (onEmitter(faces)) return;
            const Vec3 x = topo.position[vi];
            if (L.frame.height(x) <= tol) {
                ++stats.wedgesCulled;
                return;
            }
            std::optional<Wedge> w = evWedgeGeometry(topo, faces, vi, x, p, q, far, minEdge, tol, stats);
            if (!w) return;
            w->emitter = emitter;
            w->featureA = topo.patchEdge[emitter][k];
            w->key0 = lineKey(topo.patchVertex[emitter][k], int(vi));
            w->key1 = lineKey(topo.patchVertex[emitter][(k + 1) % nl], int(vi));
            w->significance = power;
            w->exclude.push_back(emitter);
            tracer.trace(*w);
        }
    };

    const std::size_t ne = topo.edges.size(), nv3 = topo.position.size();
    const std::size_t nve = nl * ne, nf = nve + nl * nv3;
    traceFeatures(scene, bvh, sceneBox, tol, options, nf, perPatch, stats, report,
                  [&](std::size_t f, WedgeTracer& tracer, DiscontinuityStats& st) {
                      if (f < nve) {
                          if (selection.edge(f % ne, emitterIndex))
                              veWedge(f / ne, f % ne, tracer, st);
                          else
                              ++st.featuresUnselected;
                      } else if (selection.vertex((f - nve) % nv3, emitterIndex)) {
                          evWedge((f - nve) / nv3, (f - nve) % nv3, tracer, st);
                      } else {
                          ++st.featuresUnselected;
                      }
                  });
}

void traceLuminaireWedges(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh,
                          const Luminaire& lum, std::span<const int> luminaireOf,
                          int emitterIndex, const FeatureEmitters& selection,
                          const DiscontinuityOptions& options, double tol,
                          std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                          DiscontinuityStats& stats, ProgressReporter& report) {
    const double minEdge = options.minOccluderEdge * scene.diameter();
    const Bounds3 sceneBox = scene.bounds();
    const double far = 2.0 * sceneBox.diagonal();  // beyond every receiver
    const auto nv = std::int64_t(topo.position.size());
    auto lineKey = [nv](int emitterVertex, int occluderVertex) {
        return std::int64_t(emitterVertex) * nv + occluderVertex;
    };
    auto ours = [&](int patch) { return luminaireOf[std::size_t(patch)] == emitterIndex; };
    auto onLuminaire = [&](const std::vector<int>& faces) {
        return std::any_of(faces.begin(), faces.end(), ours);
    };
    // Per luminaire vertex: the normals of its facets there, its neighbours
    // along the luminaire's edges, and whether it is on the luminaire's
    // boundary (an edge there has one facet of the luminaire).
    struct Corner {
        std::vector<Vec3> normals, neighbours;
        bool boundary = false;
    };
    std::vector<Corner> corners(lum.vertices.size());
    // Whether the plane through x with unit normal n has every luminaire
    // vertex on one side: an extremal event (the penumbra's outer or the
    // umbra's boundary), always kept; the others lie inside the penumbra.
    auto supportsLuminaire = [&](Vec3 x, Vec3 n) {
        bool pos = false, neg = false;
        for (int vid : lum.vertices) {
            const double s = glm::dot(n, topo.position[std::size_t(vid)] - x);
            pos |= s > tol;
            neg |= s < -tol;
            if (pos && neg) return false;
        }
        return true;
    };

    for (std::size_t k = 0; k < lum.vertices.size(); ++k) {
        Corner& c = corners[k];
        std::vector<Vec3> rim;  // other ends of the boundary edges at v
        for (int f : lum.vertexFacets[k]) {
            const auto& pv = topo.patchVertex[std::size_t(f)];
            const auto& pe = topo.patchEdge[std::size_t(f)];
            const std::size_t m = pv.size();
            c.normals.push_back(scene.patches[std::size_t(f)].normal());
            for (std::size_t i = 0; i < m; ++i) {
                if (pv[i] != lum.vertices[k]) continue;
                // Edges i -> i+1 and i-1 -> i, and their other ends.
                for (const auto& [j, other] : {std::pair{i, (i + 1) % m}, {(i + m - 1) % m, (i + m - 1) % m}}) {
                    const Vec3 y = topo.position[std::size_t(pv[other])];
                    const auto& faces = topo.edges[std::size_t(pe[j])].faces;
                    if (std::count_if(faces.begin(), faces.end(), ours) == 1)
                        rim.push_back(y);
                    c.neighbours.push_back(y);
                }
            }
        }
        // On the boundary, unless the boundary runs straight through v (a
        // lamp split along a line): there v is a corner of the outline only
        // where an outline edge inside the luminaire reaches it.
        c.boundary = !rim.empty();
        if (rim.size() == 2) {
            const Vec3 v = topo.position[std::size_t(lum.vertices[k])];
            const Vec3 u = glm::normalize(rim[0] - v), w = glm::normalize(rim[1] - v);
            if (glm::dot(u, w) < 0 && glm::length(glm::cross(u, w)) <= 1e-9) c.boundary = false;
        }
    }

    // VE wedges: luminaire vertex v, occluder edge e silhouette as seen from
    // v, on the part of e from which v is on the luminaire's outline.
    auto veWedge = [&](std::size_t k, std::size_t e, WedgeTracer& tracer,
                       DiscontinuityStats& st) {
        const auto& edge = topo.edges[e];
        if (onLuminaire(edge.faces)) return;
        const Corner& corner = corners[k];
        const int vid = lum.vertices[k];
        const Vec3 v = topo.position[std::size_t(vid)];
        const Vec3 a = topo.position[std::size_t(edge.v0)], b = topo.position[std::size_t(edge.v1)];
        if (glm::length(b - a) < minEdge) {
            ++st.wedgesCulled;
            return;
        }
        // Along the line from a point x(t) = a + t (b - a) of e to v, facet f
        // at v faces x(t) where g_f(t) = n_f . (x(t) - v) > 0, linear in t.
        // v is on the outline where its facets face x(t) both ways, or, on
        // the luminaire's boundary, where one of them faces it.
        // Buffers kept per thread: this runs for every selected (vertex,
        // edge) pair, and allocating there dominated the phase.
        const std::size_t nf = corner.normals.size();
        thread_local std::vector<double> buffer;
        if (buffer.size() < 3 * nf + 2) buffer.resize(3 * nf + 2);
        double* g0 = buffer.data();
        double* g1 = g0 + nf;
        double* cuts = g1 + nf;
        std::size_t nc = 0;
        cuts[nc++] = 0.0;
        cuts[nc++] = 1.0;
        bool anyFront = false;
        for (std::size_t i = 0; i < nf; ++i) {
            g0[i] = glm::dot(corner.normals[i], a - v);
            g1[i] = glm::dot(corner.normals[i], b - v);
            anyFront |= g0[i] > tol || g1[i] > tol;
            if ((g0[i] > 0) != (g1[i] > 0) && g0[i] != g1[i])
                cuts[nc++] = std::clamp(g0[i] / (g0[i] - g1[i]), 0.0, 1.0);
        }
        if (!anyFront) {  // behind every facet at v
            ++st.wedgesCulled;
            return;
        }
        std::sort(cuts, cuts + nc);
        auto outline = [&](double t) {
            bool front = false, back = false;
            for (std::size_t i = 0; i < nf; ++i) {
                const double g = g0[i] + t * (g1[i] - g0[i]);
                front |= g > tol;
                back |= g < -tol;
            }
            return front && (back || corner.boundary);
        };
        std::vector<std::pair<double, double>> runs;
        for (std::size_t i = 0; i + 1 < nc; ++i) {
            if (!(cuts[i + 1] > cuts[i]) || !outline(0.5 * (cuts[i] + cuts[i + 1]))) continue;
            if (!runs.empty() && runs.back().second == cuts[i])
                runs.back().second = cuts[i + 1];
            else
                runs.emplace_back(cuts[i], cuts[i + 1]);
        }
        const double len = glm::length(b - a);
        if (runs.empty() || len <= tol) {
            ++st.wedgesCulled;
            return;
        }
        const std::optional<Vec3> plane = veWedgePlane(scene, edge, v, a, b, tol, st);
        if (!plane) return;
        const Vec3 n = *plane;
        // D1 where a luminaire edge at v lies in the wedge plane.
        const bool coplanar = std::any_of(corner.neighbours.begin(), corner.neighbours.end(),
                                          [&](Vec3 y) { return std::abs(glm::dot(n, y - v)) <= tol; });
        // The outline's corners next to v are the other ends of luminaire
        // edges at v.
        double spacing = 0.0;
        if (!coplanar && !supportsLuminaire(v, n))
            for (const Vec3& y : corner.neighbours) spacing = std::max(spacing, glm::length(y - v));
        for (const auto& [t0, t1] : runs) {
            if ((t1 - t0) * len <= tol) continue;
            const Vec3 a1 = a + t0 * (b - a), b1 = a + t1 * (b - a);
            const double tm = 0.5 * (t0 + t1);
            Wedge w;
            w.ve = true;
            w.C = v;
            w.D0 = a1 - v;
            w.D1 = b1 - v;
            // The facet at v facing the middle of the run names the emitter.
            w.emitter = lum.vertexFacets[k].front();
            for (std::size_t i = 0; i < nf; ++i)
                if (g0[i] + tm * (g1[i] - g0[i]) > tol) {
                    w.emitter = lum.vertexFacets[k][i];
                    break;
                }
            w.occluder = edge.faces.front();
            w.featureA = vid;
            w.featureB = int(e);
            if (t0 == 0.0) w.key0 = lineKey(vid, edge.v0);
            if (t1 == 1.0) w.key1 = lineKey(vid, edge.v1);
            w.order = coplanar ? 1 : 2;
            w.significance = lum.power;
            w.eventSpacing = w.order == 2 ? spacing : 0.0;  // D1 events stay
            w.exclude = edge.faces;
            w.exclude.insert(w.exclude.end(), lum.vertexFacets[k].begin(),
                             lum.vertexFacets[k].end());
            w.hull = {v, a1, b1, a1 + far * glm::normalize(a1 - v),
                      b1 + far * glm::normalize(b1 - v)};
            tracer.trace(w);
        }
    };

    // EV wedges: luminaire edge pq on the outline seen from the occluder
    // vertex w (its facets face w both ways, or it is a boundary edge whose
    // facet faces w), where the plane (p, q, w) supports the occluder.
    auto evWedge = [&](std::size_t k, std::size_t vi, WedgeTracer& tracer,
                       DiscontinuityStats& st) {
        const auto& faces = topo.vertexFaces[vi];
        if (onLuminaire(faces)) return;
        const Vec3 x = topo.position[vi];
        const int eid = lum.edges[k];
        const auto& facets = lum.edgeFacets[k];
        const Vec3 e0 = topo.position[std::size_t(topo.edges[std::size_t(eid)].v0)];
        int facing = -1;
        bool back = false;
        for (int f : facets) {
            const double s = glm::dot(scene.patches[std::size_t(f)].normal(), x - e0);
            if (s > tol && facing < 0) facing = f;
            back |= s < -tol;
        }
        if (facing < 0 || (facets.size() > 1 && !back)) {
            ++st.wedgesCulled;
            return;
        }
        // p, q in the winding of the facet facing w, as for a single emitter.
        const auto& pv = topo.patchVertex[std::size_t(facing)];
        const auto& pe = topo.patchEdge[std::size_t(facing)];
        const std::size_t m = pv.size();
        std::size_t c = 0;
        while (c < m && pe[c] != eid) ++c;
        const Vec3 p = topo.position[std::size_t(pv[c])], q = topo.position[std::size_t(pv[(c + 1) % m])];
        std::optional<Wedge> w = evWedgeGeometry(topo, faces, vi, x, p, q, far, minEdge, tol, st);
        if (!w) return;
        w->emitter = facing;
        w->featureA = eid;
        w->key0 = lineKey(pv[c], int(vi));
        w->key1 = lineKey(pv[(c + 1) % m], int(vi));
        w->significance = lum.power;
        if (w->order == 2 && !supportsLuminaire(x, glm::normalize(glm::cross(w->D0, w->D1))))
            w->eventSpacing = glm::length(q - p);
        w->exclude.insert(w->exclude.end(), facets.begin(), facets.end());
        tracer.trace(*w);
    };

    const std::size_t ne = topo.edges.size(), nv3 = topo.position.size();
    const std::size_t nve = lum.vertices.size() * ne, nf = nve + lum.edges.size() * nv3;
    traceFeatures(scene, bvh, sceneBox, tol, options, nf, perPatch, stats, report,
                  [&](std::size_t f, WedgeTracer& tracer, DiscontinuityStats& st) {
                      if (f < nve) {
                          if (selection.edge(f % ne, emitterIndex))
                              veWedge(f / ne, f % ne, tracer, st);
                          else
                              ++st.featuresUnselected;
                      } else if (selection.vertex((f - nve) % nv3, emitterIndex)) {
                          evWedge((f - nve) / nv3, (f - nve) % nv3, tracer, st);
                      } else {
                          ++st.featuresUnselected;
                      }
                  });
}

}  // namespace hrad::dm
