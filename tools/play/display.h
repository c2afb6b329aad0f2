// A display the player shows frames on: the Linux framebuffer or DRM/KMS. Opened once at start;
// present() per frame neither allocates nor throws.
#pragma once

#include "player_diagnostic.h"
#include "player_frame.h"
#include "screen_layout.h"

namespace aam::player {

class Display {
public:
    virtual ~Display() = default;
    // The frame size to render (rotation already applied) and a frame format whose bytes
    // the display takes without conversion when there is one (else Rgb888).
    virtual int frameWidth() const = 0;
    virtual int frameHeight() const = 0;
    virtual PixelFormat preferredFormat() const = 0;
    // Shows one frame of frameWidth() x frameHeight(). 0 or a negative errno.
    virtual int present(const Frame& frame, Diagnostic& diag) = 0;
    // Fills the display with one colour (used to blank it when the player stops).
    virtual int clear(Rgb colour, Diagnostic& diag) = 0;
};

}  // namespace aam::player
