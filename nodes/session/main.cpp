// session — the headless session runner (a training protocol over DDS).
#include "session_runner.hpp"

int main(int argc, char** argv) { return hvt::session::Main(argc, argv); }
