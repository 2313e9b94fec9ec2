#pragma once
// Binary morphology on 0/255 masks with a square structuring element of side 2r+1, done as
// two separable passes. Yu et al. 3.2.3: opening (eq. 8, erosion then dilation) removes
// small false floor islands; closing (eq. 9, dilation then erosion) fills small holes.
// Outside the image counts as "not set" for dilation and as "set" for erosion, so a region
// touching the border is not eaten from the border.
//
// The mask is packed into bits (64 pixels per word, in the scratch plane's bytes), the boxes
// are word shifts and ORs/ANDs of neighbouring rows, and the result is unpacked to 0/255.
// Each row's bits end in a guard word of the outside value. Images too narrow for the
// scratch plane to hold two such bit planes (below ~32 pixels), or a scratch plane with row
// padding, take a byte-per-pixel path with the same result. Masks are 0/255; any other
// non-zero value is read as set by both paths (the result is 0/255). r <= 0 leaves the mask
// as it is.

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
