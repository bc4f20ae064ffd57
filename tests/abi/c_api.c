/* uvc.h as a C99 caller sees it: the header compiles as C, and a round trip through the C API
 * works from C (encode, inspect, decode, measure, names and limits). Exit 0 when all holds. */
#include <uvc/uvc.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
#define CHECK(cond)                                              \
  do {                                                           \
    if (!(cond)) {                                               \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                \
    }                                                            \
  } while (0)

int main(void) {
  enum { N = 100 };
  float xyz[3 * N], back[3 * N];
  uint64_t perm[N];
  double errors[N];
  uvc_encode_params p;
  uvc_status st;
  uvc_info info;
  uvc_error_stats es;
  uvc_limits lim;
  size_t size = 0, i;
  unsigned char* file;

  for (i = 0; i < N; ++i) { /* a spiral of unit-ish vectors, not normalized */
    const float t = (float)i / (float)N;
    xyz[3 * i] = 2.0f * t - 1.0f;
    xyz[3 * i + 1] = 0.5f - t * t;
    xyz[3 * i + 2] = 1.0f - t;
  }

  CHECK(uvc_version()[0] == (char)('0' + UVC_VERSION_MAJOR));
  CHECK(uvc_format_version()[0] == '0' + UVC_FORMAT_MAJOR);
  CHECK(strcmp(uvc_quantizer_name(UVC_QUANTIZER_OCT), "oct") == 0);
  CHECK(strcmp(uvc_quantizer_name(UVC_QUANTIZER_RINGS), "rings") == 0);
  CHECK(uvc_quantizer_name(99) == NULL);
  CHECK(strcmp(uvc_codec_name(UVC_CODEC_ORDER_FREE), "order-free") == 0);
  CHECK(strcmp(uvc_layout_name(0), "set") == 0);
  CHECK(uvc_quantizer_min_bits(UVC_QUANTIZER_SF) > 0 && uvc_quantizer_max_bits(UVC_QUANTIZER_SF) >= uvc_quantizer_min_bits(UVC_QUANTIZER_SF));
  CHECK(uvc_quantizer_max_bits(UVC_QUANTIZER_RINGS) == 0); /* not a parameter */
  lim.struct_size = sizeof lim;
  CHECK(uvc_get_limits(&lim) == UVC_OK && lim.quantizers == 2 && lim.window_bits_max > 0);
  CHECK(strcmp(uvc_code_string(UVC_ERROR_TRUNCATED), "truncated") == 0);

  uvc_encode_params_init(&p);
  file = (unsigned char*)malloc(uvc_encode_bound(N, &p));
  CHECK(file != NULL);
  if (!file) return 1;
  CHECK(uvc_encode(xyz, N, 12, &p, file, uvc_encode_bound(N, &p), &size, perm, &st) == UVC_OK);
  info.struct_size = sizeof info;
  CHECK(uvc_inspect(file, size, &info, &st) == UVC_OK && info.count == N && info.blocks == 0);
  CHECK(uvc_decode(file, size, back, 12, N, &st) == UVC_OK);
  es.struct_size = sizeof es;
  CHECK(uvc_angular_errors(back, 12, xyz, 12, N, perm, 0, errors, &es, &st) == UVC_OK);
  CHECK(es.count == N && es.max_deg == info.max_error_deg && errors[es.max_index] == es.max_deg);
  CHECK(uvc_decode(file, size / 2, back, 12, N, &st) == UVC_ERROR_TRUNCATED && st.code == UVC_ERROR_TRUNCATED);
  free(file);

  { /* an image (layout 1): 3 x 2 float pixels, one without a normal (NaN, kept as held) */
    uvc_image_desc d, got;
    uvc_image_params ip;
    uvc_decode_params dp;
    float px[6 * 3], vxyz[6 * 3], vals[6 * 3];
    uint8_t mask[6] = {1, 1, 1, 0, 1, 1}, gmask[6];
    unsigned char img[4096];
    size_t written = 0, k;
    for (k = 0; k < 18; ++k) px[k] = (k % 3 == 2) ? 1.0f : 0.05f * (float)k;
    px[9] = px[10] = px[11] = 0.0f / 0.0f;
    uvc_image_desc_init(&d);
    d.width = 3;
    d.height = 2;
    uvc_image_params_init(&ip);
    ip.max_error_deg = 0.1;
    CHECK(uvc_image_encode(&d, px, 12, 0, mask, &ip, "m", 1, img, sizeof img, &written, &st) == UVC_OK);
    info.struct_size = sizeof info;
    CHECK(uvc_inspect(img, written, &info, &st) == UVC_OK && info.layout == UVC_LAYOUT_IMAGE && info.codec == UVC_CODEC_IMAGE &&
          info.image_width == 3 && info.image_height == 2 && info.count == 6 && info.invalid_count == 1);
    CHECK(strcmp(uvc_layout_name(UVC_LAYOUT_IMAGE), "image") == 0);
    uvc_image_desc_init(&got);
    CHECK(uvc_image_inspect(img, written, &got, NULL, 0, &k, &st) == UVC_OK && k == 1 && got.pixel_type == UVC_PIXEL_F32);
    CHECK(uvc_image_decode(img, written, vxyz, vals, gmask, 6, 0, &st) == UVC_OK && gmask[3] == 0 && vals[9] != vals[9]);
    CHECK(uvc_image_decode(img, written, vxyz, NULL, NULL, 5, 0, &st) == UVC_ERROR_BUFFER_TOO_SMALL);
    uvc_decode_params_init(&dp);
    dp.max_count = 6;
    CHECK(uvc_image_describe(img, written, &dp, &got, NULL, 0, &k, &st) == UVC_OK && k == 1 && got.width == 3);
    CHECK(uvc_image_decode_with_params(img, written, vxyz, NULL, NULL, 6, &dp, &st) == UVC_OK);
    dp.max_count = 5;
    CHECK(uvc_image_describe(img, written, &dp, &got, NULL, 0, NULL, &st) == UVC_ERROR_LIMIT);
    CHECK(uvc_image_decode_with_params(img, written, vxyz, NULL, NULL, 6, &dp, &st) == UVC_ERROR_LIMIT);
    CHECK(uvc_image_decode_tile(img, written, 0, 0, vxyz, NULL, NULL, 6, &st) == UVC_ERROR_UNSUPPORTED);
    /* format 1.2: the same image in fixed-rate tiles, one tile decoded alone */
    ip.tile_size = 8;
    ip.bits = 12;
    ip.quantizer = UVC_QUANTIZER_SF;
    CHECK(uvc_image_encode(&d, px, 12, 0, mask, &ip, NULL, 0, img, sizeof img, &written, &st) == UVC_OK);
    CHECK(uvc_inspect(img, written, &info, &st) == UVC_OK && info.codec == UVC_CODEC_IMAGE_TILES && info.format_minor == 2 &&
          info.bits == 12 && info.window_bits == 3 && info.quantizer == UVC_QUANTIZER_SF && info.invalid_count == 1);
    CHECK(uvc_image_decode_tile(img, written, 0, 0, vxyz, vals, gmask, 6, &st) == UVC_OK && gmask[3] == 0 && gmask[0] == 1 && vals[9] != vals[9]);
    CHECK(UVC_IMAGE_PARAMS_SIZE_1_1 < UVC_IMAGE_PARAMS_SIZE_1_2 && UVC_IMAGE_PARAMS_SIZE_1_2 < sizeof ip);
    /* a caller built for 1.2 or 1.3 (struct_size without format_minor) keeps its tiles */
    ip.struct_size = UVC_IMAGE_PARAMS_SIZE_1_2;
    ip.format_minor = 1; /* not read at this size: tiles would be refused below 1.2 */
    CHECK(uvc_image_encode(&d, px, 12, 0, mask, &ip, NULL, 0, img, sizeof img, &written, &st) == UVC_OK);
    CHECK(uvc_inspect(img, written, &info, &st) == UVC_OK && info.codec == UVC_CODEC_IMAGE_TILES && info.format_minor == 2);
    /* one built for 1.1: the predictive codec, whatever the tile fields hold */
    ip.struct_size = UVC_IMAGE_PARAMS_SIZE_1_1;
    CHECK(uvc_image_encode(&d, px, 12, 0, mask, &ip, NULL, 0, img, sizeof img, &written, &st) == UVC_OK);
    CHECK(uvc_inspect(img, written, &info, &st) == UVC_OK && info.codec == UVC_CODEC_IMAGE);
    /* format_minor read at the full size: tiles below 1.2 are refused, 5 is not a version */
    ip.struct_size = sizeof ip;
    ip.format_minor = 1;
    CHECK(uvc_image_encode(&d, px, 12, 0, mask, &ip, NULL, 0, img, sizeof img, &written, &st) == UVC_ERROR_ARGUMENT);
    ip.tile_size = 0;
    ip.format_minor = 5;
    CHECK(uvc_image_encode(&d, px, 12, 0, mask, &ip, NULL, 0, img, sizeof img, &written, &st) == UVC_ERROR_ARGUMENT);
  }
  { /* clouds (layout 2): arrays in, bytes out, arrays back */
    uvc_cloud cloud;
    uvc_cloud_params cp;
    uvc_cloud_info ci;
    uvc_cloud_out co;
    uvc_cloud_property prop, prop_back;
    uvc_cloud_property_info pi;
    uvc_decode_params dp;
    unsigned char red[N], red_back[N];
    float pos[3 * N], pos_back[3 * N], nrm_back[3 * N];
    void* cf = NULL;
    size_t cs = 0;
    for (i = 0; i < N; ++i) {
      pos[3 * i] = (float)i;
      pos[3 * i + 1] = (float)(i % 7);
      pos[3 * i + 2] = 0.5f * (float)(i % 3);
      red[i] = (unsigned char)(i * 37);
    }
    uvc_cloud_init(&cloud);
    uvc_cloud_params_init(&cp);
    cloud.count = N;
    cloud.positions = pos;
    cloud.normals = xyz;
    prop.name = "red";
    prop.type = UVC_SCALAR_UINT8;
    prop.column = 0;
    prop.data = red;
    cloud.properties = &prop;
    cloud.property_count = 1;
    cp.keep_order = 1;
    CHECK(uvc_cloud_encode(&cloud, &cp, &cf, &cs, NULL, &st) == UVC_OK && cs > 0);
    ci.struct_size = sizeof ci;
    CHECK(uvc_cloud_inspect(cf, cs, &ci, &st) == UVC_OK && ci.count == N && ci.property_count == 1 && ci.keep_order == 1);
    CHECK(uvc_inspect(cf, cs, &info, &st) == UVC_OK && info.layout == UVC_LAYOUT_CLOUD && info.codec == UVC_CODEC_CLOUD);
    memset(&co, 0, sizeof co);
    co.struct_size = sizeof co;
    co.positions = pos_back;
    co.normals = nrm_back;
    prop_back = prop;
    prop_back.data = red_back;
    co.properties = &prop_back;
    co.property_count = 1;
    CHECK(uvc_cloud_decode(cf, cs, &co, &st) == UVC_OK);
    pi.struct_size = sizeof pi;
    uvc_decode_params_init(&dp);
    dp.max_count = N - 1;
    CHECK(uvc_cloud_inspect_with_params(cf, cs, NULL, &ci, &pi, 1, &st) == UVC_OK && strcmp(pi.name, "red") == 0);
    CHECK(uvc_cloud_inspect_with_params(cf, cs, &dp, &ci, NULL, 0, &st) == UVC_ERROR_LIMIT);
    CHECK(uvc_cloud_decode_with_params(cf, cs, &co, &dp, &st) == UVC_ERROR_LIMIT);
    CHECK(memcmp(pos, pos_back, sizeof pos) == 0 && memcmp(red, red_back, sizeof red) == 0);
    CHECK(uvc_scalar_size(UVC_SCALAR_FLOAT64) == 8 && strcmp(uvc_layout_name(UVC_LAYOUT_CLOUD), "cloud") == 0);
    uvc_free(cf);
  }
  if (failures) fprintf(stderr, "%d checks failed\n", failures);
  else printf("the C API works from C (uvc %s, container %s)\n", uvc_version(), uvc_format_version());
  return failures ? 1 : 0;
}
