#include "noise/simd.hpp"

#include "hwy/targets.h"

namespace texgraph::noise {

std::vector<const char*> simd_targets_available() {
    std::vector<const char*> names;
    for (int64_t t : hwy::SupportedAndGeneratedTargets()) names.push_back(hwy::TargetName(t));
    return names;
}

const char* simd_target_active() {
    // The chosen target is the best one still allowed by SetSupportedTargetsForTest.
    const auto targets = hwy::SupportedAndGeneratedTargets();
    return targets.empty() ? "none" : hwy::TargetName(targets.front());
}

void simd_force_target(int index) {
    if (index < 0) {
        hwy::SetSupportedTargetsForTest(0);
        return;
    }
    hwy::SetSupportedTargetsForTest(0);
    const auto targets = hwy::SupportedAndGeneratedTargets();
    if (static_cast<size_t>(index) < targets.size()) hwy::SetSupportedTargetsForTest(targets[index]);
}

}  // namespace texgraph::noise
