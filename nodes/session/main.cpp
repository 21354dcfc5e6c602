// session — the headless session runner (a training protocol over DDS).
#include "hvt/session_runner/session_runner.hpp"

int main(int argc, char** argv) { return hvt::session_runner::Main(argc, argv); }
