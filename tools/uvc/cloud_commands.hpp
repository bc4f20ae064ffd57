// uvc encode / decode / stat for clouds (layout 2): a whole point cloud or mesh in one file.
// commands.cpp hands over to these when the input is a cloud (or, decoding, a cloud file).
#pragma once

#include "commands.hpp"

#include <string>

namespace uvc::tools {

// Whether an encode input is read as a whole cloud: .ply, .pcd, .xyzn without --as-set.
bool cloud_encode_input(const EncodeArgs& a);
// Whether a file is a cloud .uvc (its header says layout 2); false for anything else.
bool is_cloud_file(const std::string& path);

int run_cloud_encode(const EncodeArgs& a);
int run_cloud_decode(const DecodeArgs& a);
int run_cloud_stat(const StatArgs& a);

}  // namespace uvc::tools
