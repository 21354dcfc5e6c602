#pragma once
/// Fuzz entry points, shared by the libFuzzer targets (clang, tests/fuzz/*/ *_fuzz.cpp) and the
/// deterministic corpus-and-mutation tests (any compiler, fuzz_inputs_test). Each takes raw
/// bytes and returns 0 when the input was accepted, 1 when it was rejected with
/// core::InputError (or, for DDS samples, by the validator). Anything else is a bug and ends
/// the process or the test: a crash, a sanitizer report, an exception of another type escaping,
/// or a failed HVT_DEMAND on a property of what was accepted.

#include <cstddef>
#include <cstdint>

namespace hvt::fuzz {

/// Scene JSON: byte 0 picks the scene (index into scenes::SceneNames()), the rest is the config
/// text, parsed as a config file is and built by scenes::MakeScene. An accepted scene is run
/// for a few hundred ticks of a sane trajectory (with peer and contact); every output must be
/// finite, |f_d_W| ≤ max_force_N and |v_d_W| ≤ max_velocity_mps.
int FuzzSceneConfig(const uint8_t* data, std::size_t size);

/// Identification model JSON (identification::ParseModelText). An accepted model must survive
/// ToJson → FromJson unchanged in shape and, when TrainerModelRunner accepts it, run forward
/// along a sane velocity profile without crashing.
int FuzzModelJson(const uint8_t* data, std::size_t size);

/// Mesh bytes through collision::LoadMesh. Byte 0 picks the file extension (.stl, .obj, .ply);
/// the rest is written to a temporary file. An accepted mesh has triangles, finite vertices and
/// indices in range, and builds a CollisionWorld.
int FuzzMeshFile(const uint8_t* data, std::size_t size);

/// DDS samples with garbage in every field: a core::HapticStateMsg and a core::ContactMsg are
/// filled from the bytes (NaN, inf, huge and denormal doubles, names without NUL, enums out of
/// range). The HapticState goes through haptics::ValidateHapticState; an accepted one must be
/// within the limits it checks, and is rendered as the peer, with the contact, in every scene
/// (finite output within the device limits). The pose also goes through vr_server's pose path
/// (vr::AnswerPose): an invalid pose is never answered, a valid one gets a finite answer.
int FuzzDdsSample(const uint8_t* data, std::size_t size);

/// The trainer console's web server (its real routes, ConsoleWeb on an in-process bus, on a
/// real port): byte 0 picks how the rest is sent — raw bytes, the path and query, a command's
/// body, the headers of a state request, WebSocket frames after a handshake with the token, or
/// raw bytes after the handshake. A JSON answer must parse; afterwards the server must still
/// answer GET /api/state with the token, 200 and JSON. Returns 0 when the request was answered
/// 2xx/101, 1 otherwise.
int FuzzWebRequest(const uint8_t* data, std::size_t size);

/// Any bytes in the DDS strings that reach the pages' JSON (HapticState, TrialEvent and
/// TrialResult user names, with garbage numbers): the console's users/results/events JSON,
/// its live frame and vr_server's pose frame must parse, every name shown in plain ASCII
/// ([A-Za-z0-9_-] and \xNN escapes). Returns 0 for a valid name, 1 for one shown escaped.
int FuzzWebDdsStrings(const uint8_t* data, std::size_t size);

}  // namespace hvt::fuzz
