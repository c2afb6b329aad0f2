// aam-play's three ways to run: batch over a parameter file, batch over an avatar stream file,
// and live (the player library paces frames from a script or live input onto a display and/or
// into -o). Each allocates what it needs before the first frame and nothing in the frame loop.
#pragma once

#include "play_args.h"

#include "aamrt/avatar_stream.h"

namespace aam::player {

int runBatch(const PlayArgs& o, int fps, Runtime& rt);
int runStreamFile(const PlayArgs& o, const PlayerOptions& play, Runtime& rt);
int runLive(const PlayArgs& o, PlayerOptions play, Runtime* rt);

// Shared by the modes: the -o writer for frames of that size and format.
bool openWriter(const PlayArgs& o, int width, int height, aamrt::PixelFormat format, int fps, FrameWriter& writer);
// Where a face from an avatar stream goes on a width x height frame (docs/player.md).
aamrt::Pose streamPose(const aamrt::Pose& sent, const aamrt::StreamSettings& stream, const Runtime& rt,
                       const PlayerOptions& play, int width, int height);

// The runtime's head pose from the player's yaw, pitch and roll in degrees.
aamrt::HeadPose headPoseOf(const float* degrees);

// Whether a stream of these settings sends the expression apart from the pose, as --stream-c
// takes it (auto: as the settings say).
bool streamSendsExpression(const PlayerOptions& play, const aamrt::StreamSettings& stream);
// The sentence why a stream of the expression apart cannot be drawn with this model (no
// C_BY_ANGLES to put the turn back), or null when it can (or the stream sends c as seen).
const char* expressionRefusal(const PlayerOptions& play, const aamrt::StreamSettings& stream, const Runtime& rt);

// The c to draw a stream frame with: the sent c, or for a stream of the expression apart
// (streamSendsExpression) the sent expression put at the sent angles (into `seen_c`, when the
// frame has angles).
const float* streamParams(const PlayerOptions& play, const aamrt::StreamSettings& stream, const Runtime& rt,
                          const float* sent_c, const aamrt::HeadAngles* sent, float (&seen_c)[aamrt::stream::kMaxModes]);

// With --stream-head, a model with the head's depth (HEAD_3D) and a frame with the head's angles
// (`sent`, degrees; null: none; `sent_pose` the frame's 2D pose): the pose the frame's c shows
// (`seen`) and the asked one (`head`), true; else false, and the frame is drawn as it is.
// `asked` (live mode with --stream-head live): the yaw and pitch, radians, the other inputs ask
// for, instead of the option's.
bool streamHeadPose(const PlayerOptions& play, const Runtime& rt, const aamrt::HeadAngles* sent,
                    const aamrt::Pose& sent_pose, aamrt::HeadPose& head, aamrt::HeadPose& seen,
                    const aamrt::HeadPose* asked = nullptr);

}  // namespace aam::player
