#pragma once
// The seeds choices were made on, in one place. A figure measured on one of them is not held out:
// sim-bench says so beside its result, and the README's figures come from kReportWalkSeed.
//
//   walks (t4t sim-bench --seed)
//     0     the decision rules and the settings of configs/assist.yaml were tuned on these walks
//     1     the rules were checked on these after they were chosen (seen, so not held out either)
//     7001  held out: the published sim-bench figures (scripts/sim_bench_table.sh); no choice was
//           made on them
//   generated datasets (t4t sim dataset --seed)
//     11-596  training data of the demo model's stages and of the tries after it (configs/sim/,
//             docs/demo_model.md, docs/robustness.md)
//     1001    the validation close-ups the demo model's stages, averages and weights were chosen on
//   Walk scenes and dataset scenes are disjoint whatever the seed: sim-bench walks have scene
//   indices from kWalkIndexBase + kSimBenchFirstWalk (t4t/sim/bench.h).
#include <cstdint>
#include <string>

namespace t4t::sim {

constexpr uint64_t kTuningWalkSeed = 0;
constexpr uint64_t kCheckWalkSeed = 1;
constexpr uint64_t kReportWalkSeed = 7001;
constexpr uint64_t kModelSelectionDataSeed = 1001;

// "seed 0: the decision rules were tuned on these walks (not held out)", ..., "seed 7001: held out".
std::string walk_seed_note(uint64_t seed);

}  // namespace t4t::sim
