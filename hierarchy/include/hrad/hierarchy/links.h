// Links of the hierarchy (Hanrahan et al. 1991): receiver element r gathers
// B_r += rho_r F_rs B_s from source element s. Stored as flat arrays, sorted
// by receiver after every refinement pass (CSR), so gathering is a
// sequential sweep, parallel over receivers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hrad::hierarchy {

/// Visibility class of a link from its shadow rays or shaft test.
enum class LinkVisibility : std::uint8_t { None = 0, Partial = 1, Full = 2 };

/// A Galerkin link's coupling against a finer integration of it
/// (HierarchicalSolver::couplingResidual): E[j], the RMS over the receiver of
/// the irradiance error from the source's basis function j, and `weighted`,
/// the RMS of the error the link delivers with the source's current
/// coefficients (largest colour channel).
struct CouplingResidual {
    std::vector<double> E;
    double weighted = 0.0;
    /// Bounds of `weighted` by the triangle inequality (largest channel):
    /// sum_j E_j |b_j|, and the coefficient oracle's
    /// E_0 |B| + max_j>0 E_j sum_j>0 |b_j|.
    double bound = 0.0, oracleBound = 0.0;
};

struct LinkSet {
    std::vector<std::int32_t> receiver;
    std::vector<std::int32_t> source;
    /// F_rs: unoccluded area-averaged form factor times the visible fraction.
    std::vector<float> formFactor;
    /// Range [lower, upper] of the point-to-element form factor over the
    /// receiver, visibility included (bounds oracle; else lower = upper = F).
    std::vector<float> lower, upper;
    std::vector<std::uint8_t> visibility;  ///< LinkVisibility
    /// The basis's coupling of each link beyond F (hierarchy/src/bases/):
    /// `couplingSize` floats per link, link l's from coupling[l *
    /// couplingSize]. None in the constant basis; the linear push's four are
    /// listed in linear_push_basis.h, a Galerkin basis's n_r x n_s block in
    /// galerkin_basis.h.
    int couplingSize = 0;
    std::vector<float> coupling;
    /// Links received by element e: [offset[e], offset[e+1]) (after sortByReceiver).
    std::vector<std::uint32_t> offset{0};

    std::size_t size() const { return receiver.size(); }
    void clear();
    void reserve(std::size_t n);
    /// n links (new ones zero), the offsets kept.
    void resize(std::size_t n);
    /// Links [at, at + other.size()) become `other`'s (same couplingSize).
    void assign(std::size_t at, const LinkSet& other);
    void swap(LinkSet& other) noexcept;
    /// Appends a link; `block` (couplingSize floats) is its coupling, zero
    /// if null.
    void push(std::int32_t r, std::int32_t s, float f, float lo, float hi, std::uint8_t v,
              const float* block = nullptr) {
        for (int k = 0; k < couplingSize; ++k) coupling.push_back(block ? block[k] : 0.f);
        receiver.push_back(r);
        source.push_back(s);
        formFactor.push_back(f);
        lower.push_back(lo);
        upper.push_back(hi);
        visibility.push_back(v);
    }
    /// Link l's coupling block.
    const float* couplingOf(std::size_t l) const {
        return coupling.data() + l * std::size_t(couplingSize);
    }
    /// Stable counting sort by receiver; builds `offset` for `elements`
    /// elements. `position`, if given, gets each link's new index by its old.
    void sortByReceiver(int elements, std::vector<std::uint32_t>* position = nullptr);
    /// Appends link l of `other` (same couplingSize) as it is.
    void pushCopy(const LinkSet& other, std::size_t l) {
        push(other.receiver[l], other.source[l], other.formFactor[l], other.lower[l],
             other.upper[l], other.visibility[l], couplingSize ? other.couplingOf(l) : nullptr);
    }
    /// Bytes held (capacity of every array, offsets included).
    std::size_t bytes() const;
};

}  // namespace hrad::hierarchy
