#include "hvt/device/simulated_people.hpp"
