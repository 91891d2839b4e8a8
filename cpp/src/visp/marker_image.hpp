#pragma once
/// @file The marker-ness image of a colour image (internal to msm::visp): what the marker
/// perception (image_markers.cpp) and the calibration target's measurement (calibration.cpp)
/// track blobs in.
#include <visp3/core/vpImage.h>

#include "msm/perception/perception.hpp"
#include "msm/sensor/depth.hpp"

namespace msm::detail {

constexpr unsigned kMarkerLevel = 128;  ///< marker-ness from which a pixel is a marker's (distance <= tolerance)

/// The marker-ness image: 255 at the markers' chromaticity (o.colour), 128 at
/// `o.colour_tolerance` from it, 0 from twice that on (and on pixels darker than
/// o.min_brightness).
void marker_image(const ColourImage& c, const ImageMarkerOptions& o, vpImage<unsigned char>& I);

}  // namespace msm::detail
