// trainer_console — the trainer's console (terminal mode; the browser dashboard is issue 9).
#include "console_app.hpp"

int main(int argc, char** argv) { return hvt::console::Main(argc, argv); }
