// haptic_node — the 1 kHz haptic loop of one user (trainer or student). Thin main: the app
// object (haptic_node_app.hpp) parses, wires and runs.
#include "hvt/haptic_node/haptic_node_app.hpp"

int main(int argc, char** argv) { return hvt::haptic_node::Main(argc, argv); }
