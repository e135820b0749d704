// Other valid combinations a scene file may pick (diffuse programs after any vertex program).
#include "programs/render_pairs.h"

namespace cgprog::detail {

std::vector<PairEntry> other_pairs() {
  return {
      entry<C8E3v_specWall, C8E2f_bumpSurf>(),
      entry<C8E6v_torus, C8E2f_bumpSurf>(),
      entry<C8E1v_bumpWall, C8_5f_bumpSurfShadowStep>(),
      entry<C8E1v_bumpWall, C8_5f_bumpSurfShadowRamp>(),
      entry<C8E5v_bumpAny, C8_5f_bumpSurfShadowStep>(),
      entry<C8E5v_bumpAny, C8_5f_bumpSurfShadowRamp>(),
  };
}

}  // namespace cgprog::detail
