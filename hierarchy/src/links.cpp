#include <hrad/core/error.h>
#include <hrad/hierarchy/links.h>

#include <algorithm>

namespace hrad::hierarchy {

void LinkSet::clear() {
    receiver.clear();
    source.clear();
    formFactor.clear();
    lower.clear();
    upper.clear();
    visibility.clear();
    coupling.clear();
    offset.assign(1, 0);
}

void LinkSet::reserve(std::size_t n) {
    receiver.reserve(n);
    source.reserve(n);
    formFactor.reserve(n);
    lower.reserve(n);
    upper.reserve(n);
    visibility.reserve(n);
    coupling.reserve(n * std::size_t(couplingSize));
}

void LinkSet::sortByReceiver(int elements, std::vector<std::uint32_t>* position) {
    const std::size_t n = size();
    offset.assign(std::size_t(elements) + 1, 0);
    for (std::int32_t r : receiver) {
        HRAD_ASSERT(r >= 0 && r < elements, "link receiver {} of {} elements", r, elements);
        ++offset[std::size_t(r) + 1];
    }
    for (int e = 0; e < elements; ++e) offset[e + 1] += offset[e];
    std::vector<std::uint32_t> pos(offset.begin(), offset.end() - 1);
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[pos[receiver[i]]++] = std::uint32_t(i);
    if (position) {
        position->resize(n);
        for (std::size_t i = 0; i < n; ++i) (*position)[order[i]] = std::uint32_t(i);
    }
    auto permute = [&](auto& v) {
        auto copy = v;
        for (std::size_t i = 0; i < n; ++i) v[i] = copy[order[i]];
    };
    permute(receiver);
    permute(source);
    permute(formFactor);
    permute(lower);
    permute(upper);
    permute(visibility);
    if (couplingSize > 0) {
        const std::size_t m = std::size_t(couplingSize);
        const std::vector<float> copy = coupling;
        for (std::size_t i = 0; i < n; ++i)
            std::copy_n(copy.begin() + std::ptrdiff_t(order[i] * m), m,
                        coupling.begin() + std::ptrdiff_t(i * m));
    }
}

std::size_t LinkSet::bytes() const {
    return receiver.capacity() * sizeof(std::int32_t) + source.capacity() * sizeof(std::int32_t) +
           formFactor.capacity() * sizeof(float) + lower.capacity() * sizeof(float) +
           upper.capacity() * sizeof(float) + visibility.capacity() +
           coupling.capacity() * sizeof(float) + offset.capacity() * sizeof(std::uint32_t);
}

}  // namespace hrad::hierarchy
