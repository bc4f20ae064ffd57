// uvc bench --stability: where each method breaks, against exact references.
//
// The sets (stability_sets) are data-gen's adversarial generators plus caps that shrink to a point
// and sets of 1, 2 and 3 vectors; tests/test_bench.cpp checks every configuration uvc ships on them.
#pragma once

#include <uvc/uvc.h>

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::tools {

struct StabilitySet {
  std::string name;         // "uniform", "poles", "seams", "tiny-cap", "sets-of-2", ...
  std::string description;
  // One or more independent sets, each encoded on its own (the sets of 1, 2 and 3 vectors are many).
  std::vector<std::vector<float>> parts;
  // Optional: named classes of the first part's vectors (near-unit: its 7 kinds of scaling), so
  // that a failure can be traced to the kind of vector.
  std::vector<std::string> class_names;
  std::vector<uint8_t> class_of;  // per vector of parts[0]
  uint64_t count() const {
    uint64_t n = 0;
    for (const auto& p : parts) n += p.size() / 3;
    return n;
  }
};

// Every set, `count` vectors each where the set has a size (seeded: the same sets every run).
std::vector<StabilitySet> stability_sets(uint64_t seed, uint64_t count);

// One uvc configuration on every part of a set, through the public API: the largest error measured
// on the decoded vectors against the file's declared bound (uvc_inspect's max_error_deg).
struct BoundCheck {
  double max_deg = 0;           // the largest measured error over the parts
  double mean_deg = 0;          // over every vector of every part
  double declared_max_deg = 0;  // the largest declared bound over the parts
  double worst_excess_deg = 0;  // max over parts of (measured - declared); <= 0 when the bound holds
  uint64_t bad_outputs = 0;
  double bits_per_vector = 0;   // all the parts' bytes * 8 / all their vectors
  bool within_bound = true;     // measured <= declared for every part
  std::string error;            // non-empty when an encode or decode failed
};
BoundCheck check_uvc(const StabilitySet& set, const uvc_encode_params& p);

}  // namespace uvc::tools
