/*
 * uvc: lossy compression of 3D unit vectors (normals, surfel and point-cloud normals, ray directions)
 * to a known angular error.
 *
 * This is the one public header of the library and its reference manual. The core is a C API:
 * plain buffers owned by the caller, fixed-size structs that start with their own size, results as
 * codes plus a message. It compiles as C99 and as C++; every function is marked UVC_API, the one
 * thing a shared libuvc exports.
 *
 * Method: Rousseau & Boubekeur, "Fast Lossy Compression of 3D Unit Vector Sets", SIGGRAPH Asia 2017
 * Technical Briefs. Vectors are grouped into windows by the Morton code of their spherical
 * coordinates, each window's cap is stretched onto the whole sphere (the paper's Eq. 19), then
 * quantized (octahedral or spherical Fibonacci). The container is specified in format/SPEC.md.
 *
 * Thread safety: every function is reentrant; nothing is global but read-only tables.
 * Output is deterministic: the same input and parameters give the same bytes for any thread count.
 * Untrusted input: uvc_inspect and uvc_decode validate every count, size, offset, checksum and
 * entropy-coded stream before use and are safe on arbitrary bytes (tests feed them every
 * truncation and every bit flip of valid files, and randomized damage checked against an
 * independent decoder). Their time and memory follow the file's size and the vectors written, not
 * the counts it declares: a count above 2^32 - 1 is refused at once, and one above the output
 * buffer (or uvc_decode_with_params' max_count) before anything is allocated or read. A valid file
 * of about 100 bytes may still declare 2^32 - 1 vectors (48 GiB of output; format/SPEC.md section
 * 18.1): size buffers from untrusted files with a limit.
 */
#ifndef UVC_H
#define UVC_H

#include <stddef.h>
#include <stdint.h>

/* What a shared libuvc exports: these functions and nothing else (the build hides every other
 * symbol). UVC_SHARED is set for consumers of a shared build by its CMake package (dllimport on
 * Windows); elsewhere the attribute is the same for the library and its callers. */
#ifndef UVC_API
#if defined(_WIN32) && defined(UVC_SHARED)
#ifdef UVC_BUILDING
#define UVC_API __declspec(dllexport)
#else
#define UVC_API __declspec(dllimport)
#endif
#elif defined(__GNUC__) || defined(__clang__)
#define UVC_API __attribute__((visibility("default")))
#else
#define UVC_API
#endif
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Library version (kept apart from the container version, see UVC_FORMAT_*). The build reads
 * the project's version from these three lines. */
#define UVC_VERSION_MAJOR 0
#define UVC_VERSION_MINOR 1
#define UVC_VERSION_PATCH 0

/* Newest container version this library writes and reads (format/SPEC.md). */
#define UVC_FORMAT_MAJOR 1
#define UVC_FORMAT_MINOR 4

/* ---- results ------------------------------------------------------------------------------- */

typedef enum uvc_code {
  UVC_OK = 0,
  UVC_ERROR_ARGUMENT = 1,        /* a parameter is out of range (bits, window bits, null pointer...) */
  UVC_ERROR_INPUT = 2,           /* input vectors: NaN, Inf or zero length */
  UVC_ERROR_BUFFER_TOO_SMALL = 3,/* destination capacity too small: size it with the bound function */
  UVC_ERROR_NOT_UVC = 4,         /* the bytes do not start with the uvc magic (a damaged magic is CORRUPT) */
  UVC_ERROR_TRUNCATED = 5,       /* the file ends before the data it declares */
  UVC_ERROR_CORRUPT = 6,         /* a checksum failed or a field is out of its valid range */
  UVC_ERROR_VERSION = 7,         /* a container major version this reader does not know */
  UVC_ERROR_UNSUPPORTED = 8,     /* a codec, quantizer or required chunk this reader does not know */
  UVC_ERROR_BOUND = 9,           /* the requested error bound cannot be met */
  UVC_ERROR_MEMORY = 10,         /* an allocation failed */
  UVC_ERROR_LIMIT = 11           /* the file declares more vectors than the caller's max_count */
} uvc_code;

/* Details of the last failure of a call: its code and a message naming the field, window or vector. */
typedef struct uvc_status {
  uvc_code code;
  char message[256];
} uvc_status;

/* A static string naming the code ("truncated", "corrupt", ...). Never NULL. */
UVC_API const char* uvc_code_string(uvc_code code);

/* The version of the library linked ("0.1.0") and the newest container version it reads and
 * writes ("1.0"), as static strings: what the header says may differ from what runs. */
UVC_API const char* uvc_version(void);
UVC_API const char* uvc_format_version(void);

/* ---- parameters ---------------------------------------------------------------------------- */

/* The quantizers uvc_encode_params.quantizer takes. */
typedef enum uvc_quantizer {
  UVC_QUANTIZER_OCT = 0, /* octahedral map, grid cells centred (Meyer et al. 2010); fastest */
  UVC_QUANTIZER_SF = 1   /* spherical Fibonacci points (Keinert et al. 2015); smallest error */
} uvc_quantizer;

/* uvc_info.quantizer of an order-free file: its ring grid, which the encoder chooses. Not a
 * parameter (uvc_encode refuses it); an enum constant of its own, with the value 0.1.0 gave it. */
enum { UVC_QUANTIZER_RINGS = 2 };
/* uvc_info.quantizer of the predictive image and cloud codecs: their residual grids (format 1.1). */
enum { UVC_QUANTIZER_IMAGE_GRID = 3, UVC_QUANTIZER_CLOUD_GRID = 4 };

/* uvc_info.layout: what the vectors of a file are (format 1.1 adds images and clouds). */
typedef enum uvc_layout {
  UVC_LAYOUT_SET = 0,   /* an unordered set of vectors */
  UVC_LAYOUT_IMAGE = 1, /* a W x H image of normals with a mask of pixels without one */
  UVC_LAYOUT_CLOUD = 2  /* points: positions, normals and named per-point properties */
} uvc_layout;

typedef enum uvc_codec {
  UVC_CODEC_FIXED_RATE = 0, /* the paper's codec: windows, uniform mapping, fixed-width codes */
  UVC_CODEC_ORDER_FREE = 1, /* error-bounded: sorted cells of the coarsest grid within the bound */
  UVC_CODEC_IMAGE = 2,      /* error-bounded, predictive: each pixel from its decoded neighbours (layout 1) */
  UVC_CODEC_CLOUD = 3,      /* error-bounded, predictive: each normal from its decoded neighbours' positions (layout 2) */
  UVC_CODEC_IMAGE_TILES = 4 /* fixed rate, layout 1: each tile its cap, the uniform mapping, b-bit codes (format 1.2) */
} uvc_codec;

typedef enum uvc_invalid_policy {
  UVC_INVALID_REJECT = 0, /* NaN, Inf or zero-length input vectors fail with UVC_ERROR_INPUT */
  UVC_INVALID_KEEP = 1    /* they are kept as "no vector": stored last in file order, decoded as (0,0,0) */
} uvc_invalid_policy;

typedef struct uvc_encode_params {
  uint32_t struct_size;    /* sizeof(uvc_encode_params); set by uvc_encode_params_init */
  uint32_t quantizer;      /* uvc_quantizer */
  uint32_t bits;           /* bits per vector, 8..32 */
  int32_t window_bits;     /* 0..20 window key bits; -1 (default) picks 13, fewer for small sets */
  uint32_t mapping;        /* 1 (default): the uniform mapping of each window onto the sphere; 0: off */
  uint32_t precise;        /* 1: try the neighbouring cells and keep the one nearest the input; 0 (default) */
  double margin;           /* relative safety margin on each window's ratio k; < 0 (default): 0.75,
                              measured best for oct and sf at 16 and 22 bits (README) */
  uint32_t invalid_policy; /* uvc_invalid_policy */
  uint32_t threads;        /* 0 (default): OpenMP's default; the output does not depend on it */
  double max_error_deg;    /* > 0: error-bounded mode (codec 1, order-free). The encoder picks the
                              coarsest ring grid whose cells all lie within this angle (degrees),
                              checks every vector by decoding it, and codes the sorted cells;
                              quantizer, bits, window_bits, mapping, precise and margin are then
                              ignored. At least 2.5e-5. 0 (default): fixed rate (codec 0). */
} uvc_encode_params;

/* Fills the defaults: oct, 16 bits, window_bits -1, mapping on, plain rounding, default margin. */
UVC_API void uvc_encode_params_init(uvc_encode_params* params);

/* The ranges uvc_encode accepts, for callers that check or offer them (the command line does). */
typedef struct uvc_limits {
  uint32_t struct_size;      /* sizeof(uvc_limits): set it before calling uvc_get_limits */
  uint32_t quantizers;       /* quantizer parameters are 0 .. quantizers - 1 (uvc_quantizer) */
  int32_t window_bits_min;   /* window_bits range (-1 also accepted: automatic) */
  int32_t window_bits_max;
  double margin_max;         /* margin in [0, margin_max] (negative: the default) */
  double max_error_min_deg;  /* max_error_deg in [max_error_min_deg, max_error_max_deg], or 0 */
  double max_error_max_deg;
  uint64_t max_count;        /* vectors per file */
} uvc_limits;

/* Fills *limits. Returns UVC_ERROR_ARGUMENT when limits is NULL or its struct_size too small. */
UVC_API uvc_code uvc_get_limits(uvc_limits* limits);

/* Bits per vector a quantizer parameter takes, min..max; both 0 for a value that is not one. */
UVC_API uint32_t uvc_quantizer_min_bits(uint32_t quantizer);
UVC_API uint32_t uvc_quantizer_max_bits(uint32_t quantizer);

/* Static names of the values uvc_info reports ("oct", "sf", "rings"; "fixed-rate", "order-free";
 * "set"), the ones the command line prints and parses; NULL for a value this library does not know. */
UVC_API const char* uvc_quantizer_name(uint32_t quantizer);
UVC_API const char* uvc_codec_name(uint32_t codec);
UVC_API const char* uvc_layout_name(uint32_t layout);

/* ---- encoding ------------------------------------------------------------------------------ */

/* An upper bound on the encoded size of count vectors with these parameters, in bytes.
 * Returns 0 when the parameters are invalid, when count exceeds 4294967295 (what uvc_encode
 * accepts) or when the bound does not fit a size_t. */
UVC_API size_t uvc_encode_bound(size_t count, const uvc_encode_params* params);

/* Encodes count vectors read as three floats (x, y, z) at xyz + i * stride bytes (stride >= 12;
 * 12 for packed data) into dst, which holds capacity bytes. Vectors need not be unit length: they
 * are normalized in double. The encoder reorders the vectors by window: when permutation is not
 * NULL it must hold count entries and receives, for each vector in file order, its input index.
 * On success *written holds the file size and the file's declared maximum error (degrees, measured
 * during encoding on these very vectors) is readable with uvc_inspect.
 * Errors: UVC_ERROR_ARGUMENT, UVC_ERROR_INPUT (message names how many vectors are invalid and the
 * first index), UVC_ERROR_BOUND (max_error_deg below what the codec can meet),
 * UVC_ERROR_BUFFER_TOO_SMALL, UVC_ERROR_MEMORY. status may be NULL. */
UVC_API uvc_code uvc_encode(const float* xyz, size_t count, size_t stride, const uvc_encode_params* params,
                            void* dst, size_t capacity, size_t* written, uint64_t* permutation,
                            uvc_status* status);

/* ---- decoding ------------------------------------------------------------------------------ */

typedef struct uvc_info {
  uint32_t struct_size;      /* sizeof(uvc_info): set it before calling uvc_inspect */
  uint32_t format_major;     /* container version of the file */
  uint32_t format_minor;
  uint32_t layout;           /* 0: unordered set */
  uint32_t codec;            /* uvc_codec */
  uint32_t quantizer;        /* uvc_quantizer */
  uint32_t bits;             /* bits per vector code */
  uint32_t window_bits;      /* window key bits */
  uint32_t mapping;          /* 1 if the uniform mapping is applied */
  uint64_t count;            /* vectors in the file, invalid ones included */
  uint64_t invalid_count;    /* vectors kept as "no vector" */
  uint64_t windows;          /* fixed rate: windows in the window table (2^window_bits); order-free:
                                0 (0.1.0 put the blocks here: it still does when struct_size is
                                UVC_INFO_SIZE_0_1, a caller built against 0.1.0) */
  uint64_t nonempty_windows; /* windows holding at least one vector (the same rule as windows) */
  uint64_t file_size;        /* bytes */
  double bits_per_vector;    /* file_size * 8 / count, everything included */
  double margin;             /* relative margin on the window ratio */
  double max_error_deg;      /* the bound the encoder guarantees for every valid vector, degrees */
  /* added after 0.1.0: filled when struct_size covers them */
  uint64_t blocks;           /* order-free: blocks of the payload, each coded on its own; fixed rate: 0 */
  /* added with format 1.1: filled when struct_size covers them, else left alone */
  uint32_t image_width;      /* layout 1 (image): the data window's size in pixels (count = width *
                                height); other layouts: 0 */
  uint32_t image_height;
} uvc_info;

/* sizeof(uvc_info) in 0.1.0, before blocks: uvc_inspect accepts it and fills the fields it had. */
#define UVC_INFO_SIZE_0_1 ((uint32_t)offsetof(uvc_info, blocks))
/* sizeof(uvc_info) before the format-1.1 fields (image_width, image_height): accepted too. */
#define UVC_INFO_SIZE_1_0 ((uint32_t)offsetof(uvc_info, image_width))

/* Reads and checks the header, the window table and every checksum of a file held in memory.
 * Errors: UVC_ERROR_ARGUMENT, UVC_ERROR_NOT_UVC, UVC_ERROR_TRUNCATED, UVC_ERROR_CORRUPT,
 * UVC_ERROR_VERSION, UVC_ERROR_UNSUPPORTED. Safe on untrusted bytes. */
UVC_API uvc_code uvc_inspect(const void* src, size_t size, uvc_info* info, uvc_status* status);

/* Decodes the file's vectors (info.count of them, in file order) as unit float triplets at
 * xyz + i * stride bytes (stride >= 12); capacity is the number of vectors xyz can hold.
 * Checks everything uvc_inspect checks first; nothing is written to xyz when the file is damaged.
 * A file declaring more vectors than capacity fails with UVC_ERROR_BUFFER_TOO_SMALL as soon as
 * its header and chunk frames are read, before its blocks are. An image file (layout 1) gives one
 * vector per pixel, row-major, as uvc_image_decode's xyz (not normalized for 8/16-bit codes;
 * (0, 0, 0) where a pixel has no normal).
 * Errors: those of uvc_inspect, UVC_ERROR_BUFFER_TOO_SMALL, UVC_ERROR_MEMORY. */
UVC_API uvc_code uvc_decode(const void* src, size_t size, float* xyz, size_t stride, size_t capacity,
                            uvc_status* status);

/* Decoding options, size-tagged like uvc_encode_params: fill them with uvc_decode_params_init. */
typedef struct uvc_decode_params {
  uint32_t struct_size; /* sizeof(uvc_decode_params); set by uvc_decode_params_init */
  uint32_t threads;     /* 0 (default): OpenMP's default; the output does not depend on it */
  uint64_t max_count;   /* > 0: a file declaring more vectors fails with UVC_ERROR_LIMIT before
                           anything is allocated or decoded (an output limit for untrusted files:
                           codec 1 stores identical vectors in no bits, so about 100 bytes may
                           declare 2^32 - 1 vectors, SPEC.md section 18.1); 0 (default): none */
} uvc_decode_params;

/* Fills the defaults: OpenMP's thread count, no count limit. */
UVC_API void uvc_decode_params_init(uvc_decode_params* params);

/* uvc_decode with options (params may be NULL: the defaults, which is what uvc_decode does).
 * The declared count is checked against max_count and capacity before any block is read.
 * Errors: those of uvc_decode, UVC_ERROR_LIMIT, UVC_ERROR_ARGUMENT (struct_size too small). */
UVC_API uvc_code uvc_decode_with_params(const void* src, size_t size, float* xyz, size_t stride,
                                        size_t capacity, const uvc_decode_params* params,
                                        uvc_status* status);

/* Recomputes the permutation uvc_encode returned for this file, from the very vectors it was
 * encoded from (count must equal info.count): for each vector in file order, its index in xyz.
 * Lets a caller that kept the originals but not the permutation compare or reorder.
 * Errors: those of uvc_inspect, and UVC_ERROR_ARGUMENT when the vectors are not the file's source. */
UVC_API uvc_code uvc_file_order(const void* src, size_t size, const float* xyz, size_t count, size_t stride,
                                uint64_t* permutation, uvc_status* status);

/* ---- measuring ----------------------------------------------------------------------------- */

typedef struct uvc_error_stats {
  uint32_t struct_size;  /* sizeof(uvc_error_stats): set it before calling uvc_angular_errors */
  uint32_t reserved;
  uint64_t count;        /* vectors compared: references that are NaN, Inf or zero are skipped */
  double mean_deg;       /* over the vectors compared, degrees */
  double rms_deg;
  double p99_deg;        /* the smallest error at least 99% of them do not exceed (nearest rank) */
  double max_deg;
  uint64_t max_index;    /* file position of the largest error (the first one) */
} uvc_error_stats;

/* The angular error of decoded vectors against their originals, as the encoder measures the bound
 * it declares, bit for bit: the reference normalized in double exactly as uvc_encode normalizes
 * it, then atan2(|a x b|, a . b) in degrees. So the max over a file's vectors equals its declared
 * max_error_deg when measured against the vectors it was encoded from.
 * decoded[j] (at decoded + j * decoded_stride bytes) is compared with the reference at index
 * permutation ? permutation[j] : j (at reference + index * reference_stride bytes; strides >= 12).
 * errors_deg, when not NULL, receives count errors in degrees, -1 where the reference is invalid;
 * stats, when not NULL, the summary. threads: 0 for OpenMP's default; the results do not depend
 * on it. Errors: UVC_ERROR_ARGUMENT (NULL pointers, strides, struct_size), UVC_ERROR_MEMORY. */
UVC_API uvc_code uvc_angular_errors(const float* decoded, size_t decoded_stride, const float* reference,
                                    size_t reference_stride, size_t count, const uint64_t* permutation,
                                    uint32_t threads, double* errors_deg, uvc_error_stats* stats,
                                       uvc_status* status);

/* ---- Clouds (layout 2) ----------------------------------------------------------------------- */

/* A point cloud or surfel set in one file (format 1.1, layout 2, codec 3; format/SPEC.md section
 * 24): positions (float32 or float64, lossless or within a per-coordinate error), normals within
 * an angular bound, predicted from the decoded positions, every other per-point property kept bit
 * for bit with its name and type, mesh faces, and the source's comments. Arrays in, bytes out:
 * no file formats here (the command line's converters read and write PLY, PCD, XYZN, OBJ).
 * Points are stored in the order that codes best (the properties and faces move with them), or in
 * the input order with keep_order; every array the decoder fills is in that stored order. */

/* Element types of positions and properties: the PLY scalar types. */
typedef enum uvc_scalar_type {
  UVC_SCALAR_INT8 = 0,
  UVC_SCALAR_UINT8 = 1,
  UVC_SCALAR_INT16 = 2,
  UVC_SCALAR_UINT16 = 3,
  UVC_SCALAR_INT32 = 4,
  UVC_SCALAR_UINT32 = 5,
  UVC_SCALAR_FLOAT32 = 6,
  UVC_SCALAR_FLOAT64 = 7
} uvc_scalar_type;

/* Bytes of one element of a uvc_scalar_type; 0 for a value that is not one. */
UVC_API uint32_t uvc_scalar_size(uint32_t type);

/* One named per-point property (a colour channel, a surfel's radius, an intensity, any PLY
 * scalar): count little-endian values of type, packed. */
typedef struct uvc_cloud_property {
  const char* name;    /* 1..255 bytes, no NUL, unique among the cloud's columns */
  uint32_t type;       /* uvc_scalar_type */
  uint32_t column;     /* its position among the source's per-point columns (see uvc_cloud) */
  const void* data;    /* encode: count values; decode: uvc_cloud_decode fills it (count values) */
} uvc_cloud_property;

/* A cloud, as the caller holds it (encoding) or wants it (decoding). Columns: the source's
 * per-point fields in its order (a PLY's vertex properties), numbered 0 .. 6 + property_count - 1:
 * position_columns, normal_columns and each property's column name one each, all distinct, so a
 * writer can put them back as they were. All zero: x y z nx ny nz, then the properties in order. */
typedef struct uvc_cloud {
  uint32_t struct_size;          /* sizeof(uvc_cloud) */
  uint32_t position_type;        /* UVC_SCALAR_FLOAT32 or UVC_SCALAR_FLOAT64 */
  uint64_t count;                /* points, at most 4294967295 */
  const void* positions;         /* count * 3 values of position_type, xyz interleaved */
  const float* normals;          /* count * 3 floats; NaN, Inf or zero length: "no normal", kept */
  uint32_t normal_type;          /* what the source held, for writers: FLOAT32 or FLOAT64 */
  uint32_t position_columns[3];
  uint32_t normal_columns[3];
  char position_names[3][16];    /* "" each: "x", "y", "z" */
  char normal_names[3][16];      /* "" each: "nx", "ny", "nz" */
  const uvc_cloud_property* properties;
  uint32_t property_count;       /* at most 65535 */
  /* Mesh faces (optional): face_count lists of vertex indices (< count), face_sizes[f] each. */
  uint64_t face_count;
  const uint32_t* face_sizes;
  const uint32_t* face_indices;  /* sum of face_sizes entries */
  uint32_t face_size_type;       /* for writers: the PLY list's count type and index type */
  uint32_t face_index_type;
  const char* face_property;     /* the list's name ("vertex_indices"); NULL: that */
  const char* comments;          /* the source's comments and metadata, text; NULL: none */
} uvc_cloud;

/* Fills the defaults: float32 positions and normals, default columns and names, no properties. */
UVC_API void uvc_cloud_init(uvc_cloud* cloud);

typedef struct uvc_cloud_params {
  uint32_t struct_size;    /* sizeof(uvc_cloud_params); set by uvc_cloud_params_init */
  uint32_t keep_order;     /* 1: the input's point order; 0 (default): the order that codes best */
  uint32_t threads;        /* 0 (default): OpenMP's default; the output does not depend on it */
  uint32_t reserved;
  double max_error_deg;    /* the bound on every valid normal, degrees (default 0.5) */
  double position_error;   /* 0 (default): positions lossless; > 0: within this per coordinate */
} uvc_cloud_params;

UVC_API void uvc_cloud_params_init(uvc_cloud_params* params);

/* Encodes a cloud into *out, a buffer the library allocates (free it with uvc_free). If order is
 * not NULL it receives count entries: stored point i is input point order[i].
 * Errors: UVC_ERROR_ARGUMENT (NULL arrays, types, names, columns, faces out of range, bounds),
 * UVC_ERROR_BOUND, UVC_ERROR_MEMORY. */
UVC_API uvc_code uvc_cloud_encode(const uvc_cloud* cloud, const uvc_cloud_params* params, void** out, size_t* out_size,
                                  uint32_t* order, uvc_status* status);

/* Frees what uvc_cloud_encode allocated (NULL is fine). */
UVC_API void uvc_free(void* p);

typedef struct uvc_cloud_info {
  uint32_t struct_size;       /* sizeof(uvc_cloud_info): set it before calling uvc_cloud_inspect */
  uint32_t position_type;
  uint64_t count, invalid_count;  /* points; points without a valid normal */
  uint32_t keep_order;        /* 1: stored in the input's order */
  uint32_t normal_type;
  uint32_t property_count;
  uint32_t face_size_type, face_index_type;
  uint64_t face_count, face_index_count;
  double max_error_deg;       /* measured on the decoded normals */
  double max_position_error;  /* measured; 0: lossless */
  double requested_max_error_deg, requested_position_error;  /* the parameters of the encode */
  uint64_t positions_bytes, normals_bytes, faces_bytes, comments_bytes;  /* chunk bodies */
  uint32_t position_columns[3], normal_columns[3];
  char position_names[3][16], normal_names[3][16];
  char face_property[256];
} uvc_cloud_info;

typedef struct uvc_cloud_property_info {
  uint32_t struct_size;       /* sizeof(uvc_cloud_property_info) */
  uint32_t type, column;
  uint64_t bytes;             /* its stream's size in the file */
  char name[256];
} uvc_cloud_property_info;

/* Reads and checks a cloud file (every checksum, the description); property i's description with
 * uvc_cloud_property_at. Errors: those of uvc_inspect; UVC_ERROR_UNSUPPORTED for a file of another
 * layout. Safe on untrusted bytes. */
UVC_API uvc_code uvc_cloud_inspect(const void* src, size_t size, uvc_cloud_info* info, uvc_status* status);
UVC_API uvc_code uvc_cloud_property_at(const void* src, size_t size, uint32_t index, uvc_cloud_property_info* info,
                                       uvc_status* status);

/* Decodes into the caller's arrays, sized from uvc_cloud_inspect: positions (count * 3 of
 * position_type), normals (count * 3 floats, invalid ones with their source bits), each
 * properties[i].data (count values; NULL: skipped, properties may be NULL with property_count 0),
 * face_sizes / face_indices (NULL: skipped), comments (comments_bytes + 1 bytes, NUL-terminated;
 * NULL: skipped). Set what you want in *cloud (the pointers below), threads as in uvc_decode.
 * Nothing is written when the file is damaged. A call asking for the comments alone (every array
 * pointer NULL) decodes no stream: the file is checked as uvc_cloud_inspect checks it.
 * Errors: those of uvc_cloud_inspect, UVC_ERROR_ARGUMENT (property_count does not match),
 * UVC_ERROR_MEMORY. */
typedef struct uvc_cloud_out {
  uint32_t struct_size;       /* sizeof(uvc_cloud_out) */
  uint32_t threads;
  void* positions;
  float* normals;
  uvc_cloud_property* properties;  /* property_count entries; data is written through */
  uint32_t property_count;
  uint32_t* face_sizes;
  uint32_t* face_indices;
  char* comments;
} uvc_cloud_out;
UVC_API uvc_code uvc_cloud_decode(const void* src, size_t size, uvc_cloud_out* out, uvc_status* status);

/* uvc_cloud_inspect with an output limit, and every property's description in the same call
 * (one read of the file, where uvc_cloud_property_at reads it once per property). params
 * (optional, NULL: no limit): max_count > 0 fails with UVC_ERROR_LIMIT when the file declares more
 * points, faces or face indices than that, so a caller sizes nothing from an untrusted file above
 * its limit (a cloud's output has no bound in its size, SPEC.md section 18.1). properties
 * (optional): property_capacity entries, each filled (struct_size set) for the first
 * min(property_capacity, info->property_count) properties; info->property_count says how many
 * the file has. Errors: those of uvc_cloud_inspect, UVC_ERROR_LIMIT. */
UVC_API uvc_code uvc_cloud_inspect_with_params(const void* src, size_t size, const uvc_decode_params* params,
                                               uvc_cloud_info* info, uvc_cloud_property_info* properties,
                                               uint32_t property_capacity, uvc_status* status);

/* uvc_cloud_decode with params (NULL: the defaults; out->threads is used when params is NULL):
 * threads, and max_count, checked on the points, faces and face indices the file declares before
 * anything is allocated or decoded (UVC_ERROR_LIMIT). */
UVC_API uvc_code uvc_cloud_decode_with_params(const void* src, size_t size, uvc_cloud_out* out,
                                              const uvc_decode_params* params, uvc_status* status);

/* The stored order of a cloud file, recomputed from its source's positions and normals (count
 * must equal the file's): stored point i is input point order[i]. The source is encoded again with
 * the file's parameters and its positions stream compared byte for byte, so a reference that is
 * not the file's source fails with UVC_ERROR_ARGUMENT instead of being matched by guess. */
UVC_API uvc_code uvc_cloud_order(const void* src, size_t size, const void* positions, uint32_t position_type,
                                 const float* normals, size_t count, uint32_t* order, uvc_status* status);


/* ---- Images (layout 1) ---------------------------------------------------------------------- */
/*
 * A normal map as one self-contained file (format/SPEC.md section 23): layout 1, codec 2 (the
 * predictive image codec), quantizer 3; or, with uvc_image_params.tile_size, codec 4 (fixed-rate
 * tiles, section 25, format 1.2: quantizer oct or sf, info.bits, the tile size 2^info.window_bits). Arrays in, bytes out; no image file formats here. Every
 * valid pixel, as written in the file's pixel type, is within the file's declared max_error_deg
 * of its source (the source normalized in double); pixels without a normal (the mask) come back
 * exactly as the source held them. uvc_inspect reports such a file (layout 1, codec 2, count =
 * width * height, image_width/height); uvc_decode gives one vector per pixel in row-major order
 * (see uvc_image_decode for what they hold).
 */

/* Pixel types: what the source's components are, and what the file restores. */
typedef enum uvc_pixel_type {
  UVC_PIXEL_F32 = 0, /* float components, the normal itself */
  UVC_PIXEL_F16 = 1, /* IEEE half components (given and returned as uint16_t bit patterns) */
  UVC_PIXEL_U8 = 2,  /* 8-bit codes v, n = 2 v / 255 - 1 */
  UVC_PIXEL_U16 = 3  /* 16-bit codes v, n = 2 v / 65535 - 1 */
} uvc_pixel_type;

/* uvc_image_desc.space */
enum { UVC_SPACE_UNKNOWN = 0, UVC_SPACE_TANGENT = 1, UVC_SPACE_WORLD = 2 };
/* uvc_image_desc.flags: conventions a writer of the image file applies; the library stores them */
enum {
  UVC_IMAGE_FLIP_Y = 1,        /* the source's y pointed down (DirectX): the stored normals are y-up,
                                  a writer negates y (codes: M - v) on the way out */
  UVC_IMAGE_COLOR_ENCODED = 2  /* float source held (n + 1) / 2 as colour */
};
#define UVC_IMAGE_NAME_MAX 64   /* channel names: at most 63 bytes and a NUL */
#define UVC_IMAGE_LAYER_MAX 256 /* the layer or part name: at most 255 bytes and a NUL */

/* What an image file describes: given to uvc_image_encode, filled by uvc_image_inspect. */
typedef struct uvc_image_desc {
  uint32_t struct_size;   /* sizeof(uvc_image_desc); set by uvc_image_desc_init */
  uint32_t width, height; /* the data window, 1 .. 2^24 each, width * height <= 2^32 - 1 */
  int32_t x, y;           /* the data window's origin */
  int32_t full_x, full_y; /* the display window */
  uint32_t full_width, full_height; /* 0 on encode: the data window */
  uint32_t pixel_type;    /* uvc_pixel_type of the values given and restored */
  uint32_t space;         /* UVC_SPACE_* */
  uint32_t flags;         /* UVC_IMAGE_* */
  uint32_t part;          /* the part (subimage) of the source the normals came from */
  uint32_t alpha;         /* 1: each pixel has a 4th component, alpha, carried exactly (its value over
                             the valid pixels must be one constant; invalid pixels' as held) */
  uint32_t background;    /* filled by inspect: 0 every pixel without a normal held the same values
                             (background_value), 1 they are stored pixel by pixel */
  float background_value[4]; /* filled by inspect when background is 0, in the pixel type's units */
  float alpha_value;      /* filled by inspect when alpha is 1: the valid pixels' alpha */
  uint64_t valid_count;   /* filled by inspect: pixels holding a normal */
  double max_error_deg;   /* filled by inspect: the declared bound */
  uint32_t lossless;      /* filled by inspect: 1 when the values are restored bit for bit */
  char layer[UVC_IMAGE_LAYER_MAX];        /* "" or the layer / part name */
  char channels[4][UVC_IMAGE_NAME_MAX];   /* x, y, z names (and alpha's when alpha is 1) */
} uvc_image_desc;

/* Zeroes *desc and sets struct_size, pixel type F32, channels "R", "G", "B" (and "A"). */
UVC_API void uvc_image_desc_init(uvc_image_desc* desc);

typedef struct uvc_image_params {
  uint32_t struct_size;  /* sizeof(uvc_image_params); set by uvc_image_params_init */
  uint32_t lossless;     /* 1: U8 and U16 codes restored bit for bit (max_error_deg ignored) */
  double max_error_deg;  /* the bound, in (0, 90) degrees */
  uint32_t threads;      /* 0 (default): OpenMP's default; the bytes do not depend on it */
  /* Format 1.2, read when struct_size covers them (uvc_image_params_init sets it): */
  uint32_t tile_size;    /* 0 (default): the predictive codec (codec 2). 8..256, a power of two: fixed-rate
                            tiles (codec 4, SPEC.md section 25): each tile_size x tile_size tile its own cap
                            and `bits`-bit codes, decodable alone (uvc_image_decode_tile); lossless must be 0
                            and max_error_deg is ignored (the file declares the measured maximum) */
  uint32_t bits;         /* tiles: bits per pixel's code, 8..32 (default 16) */
  uint32_t quantizer;    /* tiles: UVC_QUANTIZER_OCT (default) or UVC_QUANTIZER_SF */
  /* Format 1.4, read when struct_size covers it: */
  uint32_t format_minor; /* 0 (default): the newest format. 1..4: a file that readers of format 1.N
                            decode (below 4 no token stripes; below 3 no linear predictor; tiles need
                            2 or more): for pipelines whose readers are older than this library */
} uvc_image_params;
/* The struct sizes of earlier versions, accepted: a caller built before format 1.2 (its sizeof,
 * 24) gets the predictive codec and the newest format; one built for 1.2 or 1.3 the newest format.
 * A field is read only when struct_size covers it. */
#define UVC_IMAGE_PARAMS_SIZE_1_1 ((uint32_t)offsetof(uvc_image_params, tile_size))
#define UVC_IMAGE_PARAMS_SIZE_1_2 ((uint32_t)offsetof(uvc_image_params, format_minor))

/* Defaults: not lossless, max_error_deg 0.5, threads 0, tile_size 0, bits 16, quantizer oct,
 * format_minor 0. */
UVC_API void uvc_image_params_init(uvc_image_params* params);

/* Encodes an image. Pixel (x, y) component c is read at pixels + y * row_stride + x * pixel_stride
 * + c * (size of one value of desc->pixel_type) bytes, components x, y, z (and alpha); strides in
 * bytes, row_stride 0: width * pixel_stride. mask (optional, width * height bytes, row-major):
 * nonzero where a pixel holds a normal; NULL: every pixel does. A pixel without a normal keeps
 * whatever values it holds (0, NaN, a background colour), restored exactly on decode. metadata
 * (optional, metadata_size bytes) is stored as it is in the ancillary chunk `imta` (the command
 * line puts the source's attributes there, SPEC.md section 23.5).
 * When capacity is too small (or dst is NULL) the call fails with UVC_ERROR_BUFFER_TOO_SMALL and
 * *written holds the size needed. Errors: UVC_ERROR_ARGUMENT (NULL pointers, sizes, strides,
 * struct sizes, names, types, bound), UVC_ERROR_INPUT (a valid pixel with NaN, Inf or zero length,
 * a code above its type's range, or an alpha that is not constant over the valid pixels),
 * UVC_ERROR_BUFFER_TOO_SMALL, UVC_ERROR_MEMORY. */
UVC_API uvc_code uvc_image_encode(const uvc_image_desc* desc, const void* pixels, size_t pixel_stride, size_t row_stride,
                                  const uint8_t* mask, const uvc_image_params* params, const void* metadata,
                                  size_t metadata_size, void* dst, size_t capacity, size_t* written, uvc_status* status);

/* Checks an image file completely (as uvc_inspect does) and fills *desc. metadata (optional)
 * receives the `imta` chunk's bytes when metadata_capacity holds them; *metadata_size (optional)
 * their size (0 without the chunk). Errors: those of uvc_inspect, UVC_ERROR_UNSUPPORTED for a
 * file that is not an image (layout 0 or 2), UVC_ERROR_BUFFER_TOO_SMALL (metadata). */
UVC_API uvc_code uvc_image_inspect(const void* src, size_t size, uvc_image_desc* desc, void* metadata,
                                   size_t metadata_capacity, size_t* metadata_size, uvc_status* status);

/* Decodes an image file into caller arrays, each optional, each row-major and packed, each of
 * capacity pixels (at least width * height, else UVC_ERROR_BUFFER_TOO_SMALL before anything is
 * decoded):
 *   xyz:    3 floats per pixel: the value written, as float (U8/U16: 2 v / M - 1, not normalized);
 *           (0, 0, 0) where the pixel has no normal;
 *   values: 3 (4 with alpha) components per pixel in the pixel type (F16 as uint16_t bits):
 *           the decoded codes or values, and at pixels without a normal their values as held;
 *   mask:   1 where the pixel holds a normal, else 0.
 * Nothing is written when the file is damaged. Errors: those of uvc_image_inspect. */
UVC_API uvc_code uvc_image_decode(const void* src, size_t size, float* xyz, void* values, uint8_t* mask, size_t capacity,
                                  uint32_t threads, uvc_status* status);

/* The description of an image file, cheaply: the header, every chunk's checksum, IMAG and the
 * DATA payload's header, but none of its stripes (uvc_image_decode checks those before it writes
 * anything), where uvc_image_inspect decodes every stripe of an image of up to 2^24 pixels. What a
 * caller needs to size uvc_image_decode's arrays. desc, metadata, metadata_capacity, metadata_size:
 * as uvc_image_inspect (desc->lossless comes from the payload's header). params (optional, NULL:
 * no limit): max_count > 0 fails with UVC_ERROR_LIMIT when width * height is above it (an image's
 * output has no bound in its size, SPEC.md section 18.1). Errors: those of uvc_image_inspect,
 * UVC_ERROR_LIMIT. */
UVC_API uvc_code uvc_image_describe(const void* src, size_t size, const uvc_decode_params* params, uvc_image_desc* desc,
                                    void* metadata, size_t metadata_capacity, size_t* metadata_size, uvc_status* status);

/* uvc_image_decode with params (NULL: the defaults): threads, and max_count, checked on
 * width * height before anything is allocated or decoded (UVC_ERROR_LIMIT). */
UVC_API uvc_code uvc_image_decode_with_params(const void* src, size_t size, float* xyz, void* values, uint8_t* mask,
                                              size_t capacity, const uvc_decode_params* params, uvc_status* status);

/* One tile of a tiled image file (codec 4) decoded alone: the header, every chunk's checksum, IMAG,
 * the payload's header and the payload blocks that hold the tile are checked, no other tile is
 * read. Tile (tile_x, tile_y) covers pixels x in [tile_x T, min(width, (tile_x + 1) T)), y likewise,
 * T = 2^info.window_bits of uvc_inspect (info.bits: the code width); its w x h pixels are written
 * row-major and packed into xyz, values and mask (each optional, as uvc_image_decode's, of capacity
 * pixels, at least w * h, else UVC_ERROR_BUFFER_TOO_SMALL). The values of a pixel without a normal
 * are the background when the file has one set for all (desc.background 0); with one set per pixel
 * (background 1) they need the whole image (uvc_image_decode) and are written as 0. The same pixels
 * as uvc_image_decode gives, bit for bit. Errors: those of uvc_image_inspect, UVC_ERROR_UNSUPPORTED
 * for an image file that is not tiled, UVC_ERROR_ARGUMENT for a tile outside the image. */
UVC_API uvc_code uvc_image_decode_tile(const void* src, size_t size, uint32_t tile_x, uint32_t tile_y, float* xyz, void* values,
                                       uint8_t* mask, size_t capacity, uvc_status* status);

#ifdef __cplusplus
}
#endif

#endif /* UVC_H */
