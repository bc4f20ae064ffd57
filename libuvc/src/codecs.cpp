// The codec table: every (layout, codec) pairing a file may declare, and the dispatch on it.
// Adding a codec is its own file or folder plus one entry here (internal/codec.hpp says what an
// entry holds).
#include "internal/codec.hpp"

#include "internal/codec_fixed.hpp"
#include "internal/codec_orderfree.hpp"
#include "cloud/cloud_layout.hpp"
#include "image/image_file.hpp"

#include <string>

namespace uvc::detail {

namespace {

const Codec kCodecs[] = {
    // layout, codec, name, check, stats, layout operations
    {UVC_LAYOUT_SET, UVC_CODEC_FIXED_RATE, "fixed-rate", check_fixed, fixed_stats, &kFixedRateSet},
    {UVC_LAYOUT_SET, UVC_CODEC_ORDER_FREE, "order-free", check_orderfree, orderfree_stats, &kOrderFreeSet},
    {UVC_LAYOUT_IMAGE, UVC_CODEC_IMAGE, "predictive-image", image::check_file, image::stats, nullptr, image::decode_vectors, image::file_order},
    {UVC_LAYOUT_IMAGE, UVC_CODEC_IMAGE_TILES, "fixed-rate-tiles", image::check_file, image::stats, nullptr, image::decode_vectors, image::file_order},  // format 1.2
    {UVC_LAYOUT_CLOUD, UVC_CODEC_CLOUD, "predictive-cloud", cloud::check_cloud, cloud::stats, nullptr, cloud::decode_cloud_normals, cloud::file_order},
};

}  // namespace

Status find_codec(const Header& h, const Codec*& out) {
  bool codec_known = false;
  for (const Codec& c : kCodecs) {
    if (c.id != h.codec) continue;
    codec_known = true;
    if (c.layout == h.layout) {
      out = &c;
      return Status::success();
    }
  }
  // SPEC.md section 18: the codec first (C24), then its layout (C25, M1, I1, P1): a pairing not
  // in the table is UNSUPPORTED, whether or not the layout is known.
  if (!codec_known) return fail(UVC_ERROR_UNSUPPORTED, "codec " + std::to_string(h.codec) + " is unknown to this reader (written by a newer uvc?)");
  if (layout_name(h.layout)) return fail(UVC_ERROR_UNSUPPORTED, "codec " + std::to_string(h.codec) + " (" + codec_name(h.codec) + ") does not code layout " + std::to_string(h.layout) + " (" + layout_name(h.layout) + ")");
  return fail(UVC_ERROR_UNSUPPORTED, "layout " + std::to_string(h.layout) + " is unknown to this reader");
}

const Codec& set_codec_for(const uvc_encode_params& p) {
  const uint8_t id = p.max_error_deg > 0 ? UVC_CODEC_ORDER_FREE : UVC_CODEC_FIXED_RATE;
  for (const Codec& c : kCodecs)
    if (c.layout == UVC_LAYOUT_SET && c.id == id) return c;
  return kCodecs[0];  // not reached: both are in the table
}

const char* layout_name(uint32_t layout) {
  static const char* const kNames[] = {"set", "image", "cloud"};  // uvc_layout values
  return layout < sizeof kNames / sizeof kNames[0] ? kNames[layout] : nullptr;
}

const char* codec_name(uint32_t codec) {
  for (const Codec& c : kCodecs)
    if (c.id == codec) return c.name;
  return nullptr;
}

}  // namespace uvc::detail
