#include <hrad/core/error.h>
#include <hrad/hierarchy/links.h>

namespace hrad {

void LinkSet::clear() {
    receiver.clear();
    source.clear();
    formFactor.clear();
    lower.clear();
    upper.clear();
    visibility.clear();
    gradU.clear();
    gradV.clear();
    srcGradU.clear();
    srcGradV.clear();
    offset.assign(1, 0);
}

void LinkSet::reserve(std::size_t n) {
    receiver.reserve(n);
    source.reserve(n);
    formFactor.reserve(n);
    lower.reserve(n);
    upper.reserve(n);
    visibility.reserve(n);
    gradU.reserve(n);
    gradV.reserve(n);
    srcGradU.reserve(n);
    srcGradV.reserve(n);
}

void LinkSet::sortByReceiver(int elements) {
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
    permute(gradU);
    permute(gradV);
    permute(srcGradU);
    permute(srcGradV);
}

std::size_t LinkSet::bytes() const {
    return receiver.capacity() * sizeof(std::int32_t) + source.capacity() * sizeof(std::int32_t) +
           formFactor.capacity() * sizeof(float) + lower.capacity() * sizeof(float) +
           upper.capacity() * sizeof(float) + visibility.capacity() +
           (gradU.capacity() + gradV.capacity() + srcGradU.capacity() + srcGradV.capacity()) *
               sizeof(float) +
           offset.capacity() * sizeof(std::uint32_t);
}

}  // namespace hrad
