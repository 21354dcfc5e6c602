// skillid: thin main; see skillid_app.hpp.
#include <iostream>

#include "skillid_app.hpp"

int main(int argc, char** argv) {
  return hvt::skillid::RunSkillid(argc, argv, std::cout, std::cerr);
}
