#include "pshield/verify/compositional.hpp"

namespace pshield {

template CompositionalResult check_compositional<Shield>(const Shield&);

}  // namespace pshield
