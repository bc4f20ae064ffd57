// What the bench sources share that needs nlohmann::json (kept out of bench.hpp, whose users do
// not link it).
#pragma once

#include "bench.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace uvc::tools {

nlohmann::ordered_json to_json(const Measurement& m, double memcpy_1t, double memcpy_nt);
nlohmann::ordered_json paper_json();  // Table 1 as reference points (bits per vector from the ratio)
void write_text(const std::string& path, const std::string& s);  // atomically
std::string machine_description();    // "Intel(R) Xeon(R) ..., 2 logical cores"

}  // namespace uvc::tools
