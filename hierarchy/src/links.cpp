#include <hrad/core/error.h>
#include <hrad/hierarchy/links.h>

#include <tbb/parallel_for.h>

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

void LinkSet::resize(std::size_t n) {
    receiver.resize(n);
    source.resize(n);
    formFactor.resize(n);
    lower.resize(n);
    upper.resize(n);
    visibility.resize(n);
    coupling.resize(n * std::size_t(couplingSize));
}

void LinkSet::assign(std::size_t at, const LinkSet& o) {
    HRAD_ASSERT(o.couplingSize == couplingSize && at + o.size() <= size(),
                "links [{}, {}) of {}", at, at + o.size(), size());
    const auto to = std::ptrdiff_t(at);
    std::copy(o.receiver.begin(), o.receiver.end(), receiver.begin() + to);
    std::copy(o.source.begin(), o.source.end(), source.begin() + to);
    std::copy(o.formFactor.begin(), o.formFactor.end(), formFactor.begin() + to);
    std::copy(o.lower.begin(), o.lower.end(), lower.begin() + to);
    std::copy(o.upper.begin(), o.upper.end(), upper.begin() + to);
    std::copy(o.visibility.begin(), o.visibility.end(), visibility.begin() + to);
    std::copy(o.coupling.begin(), o.coupling.end(),
              coupling.begin() + to * std::ptrdiff_t(couplingSize));
}

void LinkSet::swap(LinkSet& o) noexcept {
    receiver.swap(o.receiver);
    source.swap(o.source);
    formFactor.swap(o.formFactor);
    lower.swap(o.lower);
    upper.swap(o.upper);
    visibility.swap(o.visibility);
    std::swap(couplingSize, o.couplingSize);
    coupling.swap(o.coupling);
    offset.swap(o.offset);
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
    // Each link moved to its place in parallel: a permutation, the same for
    // any thread count.
    auto each = [&](auto&& f) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 8192), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
        });
    };
    if (position) {
        position->resize(n);
        each([&](std::size_t i) { (*position)[order[i]] = std::uint32_t(i); });
    }
    auto permute = [&](auto& v) {
        std::remove_reference_t<decltype(v)> sorted(n);
        each([&](std::size_t i) { sorted[i] = v[order[i]]; });
        v.swap(sorted);
    };
    permute(receiver);
    permute(source);
    permute(formFactor);
    permute(lower);
    permute(upper);
    permute(visibility);
    if (couplingSize > 0) {
        const std::size_t m = std::size_t(couplingSize);
        std::vector<float> sorted(coupling.size());
        each([&](std::size_t i) {
            std::copy_n(coupling.begin() + std::ptrdiff_t(order[i] * m), m,
                        sorted.begin() + std::ptrdiff_t(i * m));
        });
        coupling.swap(sorted);
    }
}

std::size_t LinkSet::bytes() const {
    return receiver.capacity() * sizeof(std::int32_t) + source.capacity() * sizeof(std::int32_t) +
           formFactor.capacity() * sizeof(float) + lower.capacity() * sizeof(float) +
           upper.capacity() * sizeof(float) + visibility.capacity() +
           coupling.capacity() * sizeof(float) + offset.capacity() * sizeof(std::uint32_t);
}

}  // namespace hrad::hierarchy
