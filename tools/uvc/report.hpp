// How uvc stat prints its figures, for every layout: --json as JSON, else one "key value" line each.
#pragma once

#include <nlohmann/json.hpp>

namespace uvc::tools {

void print_report(const nlohmann::ordered_json& j, bool json);

}  // namespace uvc::tools
