// The C interface of the image-decoder module (librt_oiio.so), the one part of rt that links
// OpenImageIO. The input stage decodes PNG and JPEG itself and opens the module with dlopen on
// the first image of any other format (image_decoder.cpp), so a process that decodes no such
// image never maps OpenImageIO and the libraries it pulls in. Plain C types only; nothing is thrown
// across this interface.
//
// Memory: the caller owns the pixels. Once the module has read the image's header and accepted
// its size, it asks the caller's allocate function for the texel storage and decodes into it;
// the module returns nothing that the caller must free.
#pragma once

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

// Largest width and largest height decoded. A larger header is refused before any pixel is
// read, so a small file claiming a huge image cannot make anyone allocate for it.
#define RT_IMAGE_DECODER_MAX_DIMENSION 16384

// The exported functions' names, for dlsym. The suffix versions the interface: a changed
// signature gets a new name, so a stale module fails to load instead of being called wrongly.
#define RT_IMAGE_DECODER_SYMBOL "rt_oiio_decode_image_v1"
#define RT_IMAGE_DECODER_PREPARE_SYMBOL "rt_oiio_prepare_v1"

// The exported build id's name: a NUL-terminated string, the RT_BUILD_ID the module was built
// with. The loader calls nothing in a module whose id is not its own (rt and its module are built
// and installed together).
#define RT_IMAGE_DECODER_BUILD_ID_SYMBOL "rt_oiio_build_id"
extern const char rt_oiio_build_id[];

// Makes OpenImageIO use only the readers compiled into it: its plugin search path emptied, its
// debug printing off, and its catalogue of formats built now, so no later call scans for plugins.
// OpenImageIO 2.4 adds the folders of OIIO_LIBRARY_PATH and LD_LIBRARY_PATH to the search when it
// builds the catalogue, and reads OPENIMAGEIO_OPTIONS (which can set the search path) when its
// library loads: the loader hides those variables while it opens the module and calls this.
// Called once, before any decode. Returns 0, or nonzero when OpenImageIO has no reader.
int rt_oiio_prepare_v1(void);
typedef int (*rt_prepare_fn)(void);

// Returns storage for width × height texels of 4 floats each (RGBA, row-major, row 0 at the
// top), or NULL to abandon the decode. Called at most once per decode, and only with
// 0 < width, height ≤ RT_IMAGE_DECODER_MAX_DIMENSION. Must not throw.
typedef float* (*rt_image_allocate_fn)(void* context, int width, int height);

// Decodes the encoded image in bytes[0, size) (PNG, JPEG, anything OpenImageIO reads from
// memory) to float RGBA as OpenImageIO converts it: an 8-bit sample c becomes c · (1/255) in
// float, a 16-bit one c · (1/65535), each within one ulp of c / 255 or c / 65535 and equal to it
// for 0, powers of two and the maximum (1.0). No colour conversion: decoding sRGB is the
// caller's. One channel is gray (R = G = B, A = 1), two are gray and alpha, three are RGB
// (A = 1), and of four or more the first four are RGBA. Alpha stays unassociated (straight), as
// PNG and glTF define it. Only the first subimage's top MIP level is read.
//
// format_hint is a file name or an extension ("texture.png", ".jpg", "png") choosing the reader
// to try first. When it is NULL or empty, names no known format, or its reader refuses the
// bytes, every other reader that reads from memory is tried in turn (content sniffing).
//
// Returns 0 on success. Otherwise returns nonzero and, if error_capacity > 0, writes a
// NUL-terminated message, truncated to error_capacity bytes, to error; storage already
// allocated then holds unspecified values. Safe to call from several threads at once.
int rt_oiio_decode_image_v1(const unsigned char* bytes, size_t size, const char* format_hint,
                            rt_image_allocate_fn allocate, void* context, char* error,
                            size_t error_capacity);

typedef int (*rt_decode_image_fn)(const unsigned char* bytes, size_t size, const char* format_hint,
                                  rt_image_allocate_fn allocate, void* context, char* error,
                                  size_t error_capacity);

#ifdef __cplusplus
}
#endif
