#pragma once
// BC7 (BPTC UNORM) block encoding, written from the format's definition in Khronos'
// ARB_texture_compression_bptc (the same blocks as Direct3D's BC7): a 4x4 block of RGBA8
// texels becomes 16 bytes.
//
// Modes tried per block, the one with the smallest squared error kept:
// - mode 6: one subset, RGBA endpoints of 7 bits + a p-bit each, 4-bit indices (the baseline);
// - mode 1: two subsets, RGB endpoints of 6 bits + a p-bit shared per subset, 3-bit indices;
// - mode 3: two subsets, RGB endpoints of 7 bits + a p-bit each, 2-bit indices;
//   (modes 1 and 3 on the partitions of the 64 whose subsets lie closest to a line each:
//   every partition is ranked by the residual of a principal-axis fit, the best few encoded);
// - mode 5: one subset, RGB of 7 bits and alpha of 8 bits with indices of their own (2-bit
//   each), for blocks whose alpha varies independently of the colour.
// Modes 1 and 3 decode alpha as 255: they are tried on opaque blocks only.
//
// Each endpoint pair starts from the principal axis of its texels, quantised with the p-bits
// that fit best, then refined once by least squares on the chosen indices. The error is the
// sum of squared 8-bit differences over R, G, B and A (each equally weighted; sRGB data is
// compressed as encoded, as libsquish does for BC1).
//
// Deterministic: a block's bytes depend only on its texels and the options; pure functions,
// safe to call from any number of threads.

#include <cstdint>

namespace texgraph {

struct Bc7Options {
    /// Bit m set: mode m may be used (modes 1, 3, 5 and 6 are implemented; others are ignored).
    /// At least one of modes 5 and 6 must be allowed: they encode any block.
    unsigned modes = (1u << 1) | (1u << 3) | (1u << 5) | (1u << 6);
    /// How many of the best-ranked partitions modes 1 and 3 encode in full (1 to 64).
    int partitions = 2;
    /// Modes 1 and 3 are tried on a block only where mode 6 leaves a mean squared error (in
    /// 8-bit units, over R, G, B and A) above this; 0: on every block. The default keeps the
    /// search to the blocks that need it (4-12% of them on the gallery's colour textures), at a
    /// quarter to a third of the time of searching every block (with 3 partitions), 0.1-0.8 dB
    /// below it.
    float two_subset_mse = 1.0f;
};

/// Encodes one block: `rgba` holds 16 texels, row-major (x fastest), 4 bytes each;
/// `valid` has bit (4y + x) set for texels inside the image (the others are ignored: a block
/// on the image's right or bottom edge). Writes 16 bytes to `out`.
void encode_bc7_block(const uint8_t rgba[64], uint16_t valid, uint8_t out[16],
                      const Bc7Options& options = {});

/// Encodes a strip of up to 4 rows of an RGBA8 image `width` texels wide (`rows` rows from
/// `rgba`, rows tightly packed) into ceil(width / 4) blocks at `out`.
void encode_bc7_strip(const uint8_t* rgba, int width, int rows, uint8_t* out, const Bc7Options& options = {});

/// The mode of an encoded block (0-7), or -1 for the reserved encoding (first byte 0).
int bc7_block_mode(const uint8_t block[16]);

}  // namespace texgraph
