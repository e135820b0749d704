// The Toolkit's program pairs (scenes 21–24).
#include "programs/render_pairs.h"

namespace cgprog::detail {

std::vector<PairEntry> toolkit_pairs() {
  return {
      entry<C8E1v_bumpWall, C8E2f_bumpSurf>(),
      entry<C8E3v_specWall, C8E4f_specSurf>(),
      entry<C8E5v_bumpAny, C8E2f_bumpSurf>(),
      entry<C8E6v_torus, C8E4f_specSurf>(),
  };
}

}  // namespace cgprog::detail
