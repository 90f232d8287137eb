// Links of the hierarchy (Hanrahan et al. 1991): receiver element r gathers
// B_r += rho_r F_rs B_s from source element s. Stored as flat arrays, sorted
// by receiver after every refinement pass (CSR), so gathering is a
// sequential sweep, parallel over receivers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hrad {

/// Visibility class of a link from its shadow rays or shaft test.
enum class LinkVisibility : std::uint8_t { None = 0, Partial = 1, Full = 2 };

struct LinkSet {
    std::vector<std::int32_t> receiver;
    std::vector<std::int32_t> source;
    /// F_rs: unoccluded area-averaged form factor times the visible fraction.
    std::vector<float> formFactor;
    /// Range [lower, upper] of the point-to-element form factor over the
    /// receiver, visibility included (bounds oracle; else lower = upper = F).
    std::vector<float> lower, upper;
    std::vector<std::uint8_t> visibility;  ///< LinkVisibility
    /// The linear push's coupling (hierarchy/src/bases/linear_push_basis.h;
    /// zero in the constant basis). Gradient of the point-to-source form
    /// factor over the receiver, in the receiver patch's frame (u, v); zero
    /// unless fully visible.
    std::vector<float> gradU, gradV;
    /// Gradient of the source's point factor to the receiver over the source,
    /// in the source patch's frame, times A_s / A_r: with the first moment
    /// of the source's radiosity it gives what a varying source sends.
    std::vector<float> srcGradU, srcGradV;
    /// Links received by element e: [offset[e], offset[e+1]) (after sortByReceiver).
    std::vector<std::uint32_t> offset{0};

    std::size_t size() const { return receiver.size(); }
    void clear();
    void reserve(std::size_t n);
    void push(std::int32_t r, std::int32_t s, float f, float lo, float hi, std::uint8_t v,
              float gu = 0.f, float gv = 0.f, float sgu = 0.f, float sgv = 0.f) {
        gradU.push_back(gu);
        gradV.push_back(gv);
        srcGradU.push_back(sgu);
        srcGradV.push_back(sgv);
        receiver.push_back(r);
        source.push_back(s);
        formFactor.push_back(f);
        lower.push_back(lo);
        upper.push_back(hi);
        visibility.push_back(v);
    }
    /// Stable counting sort by receiver; builds `offset` for `elements` elements.
    void sortByReceiver(int elements);
    /// Bytes held (capacity of every array, offsets included).
    std::size_t bytes() const;
};

}  // namespace hrad
