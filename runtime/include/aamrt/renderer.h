// The fixed-point renderer: appearance parameters c -> a frame, into caller-owned memory.
//
// Life cycle (TFLite Micro style): ask arenaBytes(model), hand that much 16-byte-aligned memory
// to init(), then call render() as often as needed. After init nothing is allocated, nothing
// throws, and every per-frame loop has bounds fixed by the model and the frame size.
#pragma once

#include "aamrt/model.h"
#include "aamrt/status.h"

#include <cstddef>
#include <cstdint>

namespace aamrt {

enum class PixelFormat : int {
    Gray8,     // 1 byte: luma (BT.601 weights for colour models)
    Rgb888,    // 3 bytes: R, G, B
    Rgb565,    // 2 bytes, little-endian u16 rrrrrggggggbbbbb (the usual framebuffer layout)
    Rgb565Be,  // 2 bytes, big-endian u16 (SPI display controllers)
    Xrgb8888,  // 4 bytes, little-endian u32 0xXXRRGGBB: bytes B, G, R, 0xFF
};
int bytesPerPixel(PixelFormat format);
const char* formatName(PixelFormat format);
// Parses "gray8", "rgb888", "rgb565", "rgb565be", "xrgb8888"; false when unknown.
bool parseFormat(const char* name, PixelFormat* format);

struct Frame {
    std::uint8_t* pixels = nullptr;
    int width = 0, height = 0;
    int stride = 0;  // bytes per row, at least width * bytesPerPixel(format)
    PixelFormat format = PixelFormat::Rgb888;
};

struct Color {
    std::uint8_t r = 0, g = 0, b = 0;
};

// Where the face goes: a reference-frame point p lands at scale * R(rotation) * (p - anchor) + t,
// anchor = centre of the mean shape's bounding box (the float renderer's rule).
struct Pose {
    float scale = 1.0f;
    float rotation = 0.0f;  // radians, counter-clockwise on screen
    float tx = 0.0f, ty = 0.0f;
};
// The light of the frame the face was seen in, against the model's own: each colour channel's
// value v becomes gain * (v - 128) + 128 + offset (grey levels, before the clamp to 0..255):
// contrast about mid-grey, then brightness, so that the two vary apart (a gain about 0 would
// move a face's brightness with every change of its contrast). R, G, B in that order; a grey
// model uses [0]. The identity leaves every pixel as render() without it draws.
struct Light {
    float gain[3] = {1.0f, 1.0f, 1.0f};
    float offset[3] = {0.0f, 0.0f, 0.0f};
};
inline constexpr float kMaxLightGain = 16.0f;     // gains within [1/16, 16]
inline constexpr float kMaxLightOffset = 512.0f;  // offsets within +-512 grey levels

// The head's pose in 3D (radians; docs/pose3d.md's conventions, the face's own frame, rotation
// = roll * pitch * yaw): yaw positive = the head turned to the image's right, pitch positive =
// the chin down, roll positive = counter-clockwise on screen. All 0: the face looks straight at
// the camera. Rendering at a head pose needs a model with HEAD_3D (Model::hasHead3d).
struct HeadPose {
    float yaw = 0.0f, pitch = 0.0f, roll = 0.0f;
};
inline constexpr float kMaxHeadAngle = 6.2832f;  // |angle| <= 2 pi

// The head pose at which the model's training faces stand (its reference frame): rendering at
// it draws what render() without a head pose draws. All 0 for a model without HEAD_3D.
HeadPose referenceHeadPose(const Model& model);

// c of an expression seen at a head pose: `expression` the expression at the reference pose
// (aam-track --frontal-c's c, docs/pose3d.md), c = expression + J (head - referenceHeadPose), J
// the model's C_BY_ANGLES, m = modeCount() values each (c may be the expression itself). Drawn
// in 2D, c shows the face as the 2D model saw it at that pose, its texture included. NoCByAngles
// for a model without the section, BadParams for null pointers or m != modeCount(), BadPose
// for an angle not finite or beyond +-kMaxHeadAngle. m*3 multiply-adds, no allocation.
Status cAtHead(const Model& model, const float* expression, int m, const HeadPose& head, float* c);

// The mean shape's bounding box scaled to fill width x height less margin*min(width,height) on
// every side, centred.
Pose defaultPose(const Model& model, int width, int height, float margin = 0.05f);

// Working memory the renderer needs for `model`, in bytes (independent of the frame size).
std::size_t arenaBytes(const Model& model);

class Renderer {
public:
    // `arena` must be 16-byte aligned and at least arenaBytes(model) long; it and `model` must
    // outlive the renderer. Carves every buffer out of the arena and clears it.
    Status init(const Model& model, void* arena, std::size_t arena_bytes);

    // Values of c beyond +-limit sd are clamped (default 3). Range (0, 6]; larger values could
    // overflow the fixed-point accumulators, so they are refused.
    Status setClampSd(float limit);
    float clampSd() const { return clamp_sd_; }

    // The hand-written SIMD kernels: Widest (default) takes AVX-512 (F, BW, VL) and AVX2 on
    // x86-64 CPUs that have them, else SSE2 (x86-64) or NEON (ARM); NoAvx512 stops at AVX2,
    // NoAvx2 at SSE2; None runs the portable code that defines the integers. Every choice
    // renders the same bytes (the tests compare them); the others exist for those tests and
    // for benchmarks. usesAvx512() and usesAvx2() say which of those render.
    enum class Simd { Widest, NoAvx512, NoAvx2, None };
    Renderer() { setSimd(Simd::Widest); }
    void setSimd(Simd simd);
    Simd simd() const { return simd_; }
    bool usesAvx512() const { return avx512_; }
    bool usesAvx2() const { return avx2_; }

    // Renders c (count <= modeCount() values; missing modes are 0; NaN and infinities are taken
    // as 0) placed by `pose` on `background`. Fills the whole frame.
    Status render(const float* c, int count, const Pose& pose, const Frame& frame, Color background);
    // The same under `light` (null: the model's own light). A gain or offset out of its range
    // or not a number is Status::BadParams, nothing drawn. Costs one multiply-add a texture
    // value (the texture, not the frame: a few thousand values however large the frame).
    Status render(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                  const Light* light);
    // The same with the head turned to `head` (null: as render() above, the 2D face). The 2D
    // shape of c is lifted to 3D by the model's depths (HEAD_3D), turned from the reference
    // pose to `head`, projected (weak perspective: `pose` still places and scales it), and its
    // triangles drawn far to near, those facing away left out. Status::NoHead3d for a model
    // without HEAD_3D, BadPose for an angle not finite or beyond +-kMaxHeadAngle. Costs n*m
    // multiply-adds and a sort of the T triangles more than the 2D render.
    Status render(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                  const Light* light, const HeadPose* head);
    // The same for c whose 2D shape shows the head at `seen`, not at the reference pose: c
    // tracked from a turned face (its angles sent beside it, the avatar stream's), shown at
    // `head` instead. At head == seen it draws about the 2D face (the triangles facing away
    // still left out). The same checks and cost.
    Status render(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                  const Light* light, const HeadPose& head, const HeadPose& seen);

    // Counts of the last render, for tests and the benchmark.
    std::uint32_t lastCoveredPixels() const { return covered_; }
    std::uint32_t lastNonFiniteParams() const { return non_finite_; }
    // Triangles of the last render at a head pose left out because they faced away (0 in 2D).
    std::uint32_t lastCulledTriangles() const { return culled_; }
    // Where point i of the last render landed in the frame (pixels); false out of range or far.
    bool placedPoint(int i, float* x, float* y) const;

    // Arena bytes the carved buffers actually use (equals arenaBytes(model)).
    std::size_t arenaUsed() const { return used_; }

private:
    void computeWeights(const float* c, int count);
    void computeShape();
    void placeShape(const Pose& pose);
    void turnHead(const HeadPose& head, const HeadPose* seen);
    Status draw(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                const Light* light, const HeadPose* head, const HeadPose* seen);
    int orderTriangles();
    void computeTexture();
    void applyLight(const Light& light);
    void fillReference();

    const Model* model_ = nullptr;
    float clamp_sd_ = 3.0f;
    Simd simd_ = Simd::Widest;
    bool avx512_ = false, avx2_ = false;  // set by setSimd from the choice and this CPU
    int texture_fraction_ = 0;  // fraction bits of the int16 texture accumulators
    std::uint32_t covered_ = 0, non_finite_ = 0, culled_ = 0;
    std::size_t used_ = 0;
    // Buffers inside the arena.
    std::int32_t* shape_weights_ = nullptr;    // [m]
    std::int16_t* texture_weights_ = nullptr;  // [m]
    float* shape_ = nullptr;                   // [2n] reference-frame pixels
    std::int64_t* placed_ = nullptr;           // [2n] output pixels, 1/256 fixed point
    std::uint8_t* far_ = nullptr;              // [n] 1 when a placed point is too far out to draw
    std::int16_t* texture_ = nullptr;          // [L] grey levels per sample and channel, unclamped
    std::uint8_t* reference_ = nullptr;        // [(W+2)(H+2)ch] with a one-pixel zero border
    // Only for a model with HEAD_3D (else null and not in the arena):
    float* unit_weights_ = nullptr;            // [m] c / sd, clamped
    float* depth_ = nullptr;                   // [n] each point's depth once turned (larger = farther)
    float* triangle_depth_ = nullptr;          // [T] sort keys
    std::uint16_t* order_ = nullptr;           // [T] triangles to draw, far to near
};

}  // namespace aamrt
