// A false-colour PNG of per-pixel angular errors with its scale drawn in: the image, then a band
// below it holding the colour bar from 0 to the full scale and its end and middle values in
// degrees (a 3x5 pixel font, drawn at twice its size). Colours are heat_color's (image_io.hpp):
// black 0, red 1/3, yellow 2/3, white at or above the scale; pixels without a normal are
// transparent. The PNG is at least 96 pixels wide so the labels fit.
#pragma once

#include "image_io.hpp"

#include <string>
#include <vector>

namespace uvc::io {

// errors_deg: width * height of layout, negative where there is no normal; scale_deg > 0.
void write_heatmap(const std::string& path, int width, int height, const double* errors_deg, double scale_deg,
                   const std::vector<std::string>& inputs = {});

}  // namespace uvc::io
