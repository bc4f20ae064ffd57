// uvc_inspect on arbitrary bytes: no crash, no leak, a message with every refusal, and what it
// reports of a file it accepts is consistent.
#include "common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  uvc_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  uvc_status st;
  const uvc_code c = uvc_inspect(data, size, &info, &st);
  uvc_fuzz::last_code = c;
  if (c != UVC_OK) {
    FUZZ_CHECK(st.code == c && std::strlen(st.message) > 0, "refused without a message");
    return 0;
  }
  // A set (codecs 0 and 1) or an image (layout 1, codec 2, format 1.1).
  const bool set = info.layout == UVC_LAYOUT_SET && info.codec <= UVC_CODEC_ORDER_FREE;
  const bool image = info.layout == UVC_LAYOUT_IMAGE && info.codec == UVC_CODEC_IMAGE && info.format_minor >= 1 &&
                     info.count == uint64_t(info.image_width) * info.image_height;
  FUZZ_CHECK(info.format_major == UVC_FORMAT_MAJOR && (set || image), "major %u layout %u codec %u", info.format_major, info.layout, info.codec);
  FUZZ_CHECK(info.invalid_count <= info.count && info.file_size == size, "counts or size");
  FUZZ_CHECK(info.nonempty_windows <= info.windows, "%llu non-empty of %llu windows", (unsigned long long)info.nonempty_windows,
             (unsigned long long)info.windows);
  FUZZ_CHECK(info.max_error_deg >= 0 && info.max_error_deg <= 180, "max error %g", info.max_error_deg);
  // The same bytes inspect the same way: nothing depends on state left by an earlier call.
  uvc_info again;
  std::memset(&again, 0, sizeof again);
  again.struct_size = sizeof again;
  FUZZ_CHECK(uvc_inspect(data, size, &again, nullptr) == UVC_OK && std::memcmp(&info, &again, sizeof info) == 0, "second inspect differs");
  return 0;
}
