#pragma once
// Binary morphology on 0/255 masks with a square structuring element of side 2r+1, done as
// two separable passes. Yu et al. 3.2.3: opening (eq. 8, erosion then dilation) removes
// small false floor islands; closing (eq. 9, dilation then erosion) fills small holes.
// Outside the image counts as "not set" for dilation and as "set" for erosion, so a region
// touching the border is not eaten from the border.

#include "host/vision/image.hpp"

namespace ge::vision {

// scratch: a plane of the same size, overwritten.
void erode(const PlaneView& mask, const PlaneView& scratch, int r) noexcept;
void dilate(const PlaneView& mask, const PlaneView& scratch, int r) noexcept;
inline void morph_open(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  erode(mask, scratch, r);
  dilate(mask, scratch, r);
}
inline void morph_close(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  dilate(mask, scratch, r);
  erode(mask, scratch, r);
}

// morph_open then morph_close, the same result in three passes instead of four.
void morph_open_close(const PlaneView& mask, const PlaneView& scratch, int r) noexcept;

}  // namespace ge::vision
