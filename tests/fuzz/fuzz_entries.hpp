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

}  // namespace hvt::fuzz
