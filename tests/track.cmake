# Tracking tests (aam-track, tools/track/): the committed clip of the talking-face video piped
# through ffmpeg as a user does, the outputs, forward-backward drift, bad input.
if(TARGET aam-track AND TARGET aam AND TARGET aam-play AND TARGET aam_fake_v4l2)
  add_test(NAME "aam-track: the committed clip stays locked, comes back forward-backward, bad input refused"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track/track_cli_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   $<TARGET_FILE:aam-play> ${AAM_DATA_DIR}
                   $<TARGET_FILE:aam_fake_v4l2>)
endif()

# One output failing part way (a file size limit standing in for a full disk) keeps the others.
if(TARGET aam-track AND TARGET aam)
  add_test(NAME "aam-track: an output that fails part way is named and the others are still written"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track/track_outputs_cli_test.sh $<TARGET_FILE:aam>
                   $<TARGET_FILE:aam-track> ${AAM_DATA_DIR})
endif()

# The call in another light: the light in the stream, held frames, version 1 for older players.
if(TARGET aam-track AND TARGET aam AND TARGET aam-play AND TARGET aam-face-psnr)
  add_test(NAME "avatar call in another light: the light travels with the face, every frame keeps its slot"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track/call_light_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   $<TARGET_FILE:aam-play> $<TARGET_FILE:aam-face-psnr> ${AAM_DATA_DIR})
  set_tests_properties("avatar call in another light: the light travels with the face, every frame keeps its slot"
                       PROPERTIES LABELS "stream")
endif()

# A model with a 3D shape: the head's angles in --landmarks-out, over OSC and in the stream.
if(TARGET aam-track AND TARGET aam AND TARGET aam-play)
  add_executable(stream_angles_dump ${CMAKE_CURRENT_SOURCE_DIR}/track/stream_angles_dump.cpp)
  target_link_libraries(stream_angles_dump PRIVATE aam_runtime_host)
  add_test(NAME "aam-track with a 3D model: the head's angles in the landmarks, over OSC and in the stream"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track/track_pose3d_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   $<TARGET_FILE:aam-play> $<TARGET_FILE:stream_angles_dump> ${AAM_DATA_DIR})
  set_tests_properties("aam-track with a 3D model: the head's angles in the landmarks, over OSC and in the stream"
                       PROPERTIES LABELS "stream")
endif()

# The tool that measures version 5's starting odds, on the committed clip's call.
if(TARGET aam-track AND TARGET aam AND TARGET aam-stream-contexts)
  add_test(NAME "aam-stream-contexts: version 5's starting odds measured from a version 4 call"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track/stream_contexts_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   $<TARGET_FILE:aam-stream-contexts> ${AAM_DATA_DIR})
  set_tests_properties("aam-stream-contexts: version 5's starting odds measured from a version 4 call"
                       PROPERTIES LABELS "stream")
endif()
