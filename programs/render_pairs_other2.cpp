// Other valid combinations a scene file may pick (the rest).
#include "programs/render_pairs.h"

namespace cgprog::detail {

std::vector<PairEntry> other_pairs_b() {
  return {
      entry<C8E6v_torus, C8_5f_bumpSurfShadowStep>(),
      entry<C8E6v_torus, C8_5f_bumpSurfShadowRamp>(),
      entry<C8E3v_specWall, C8_5f_specSurfShadowStep>(),
      entry<C8E3v_specWall, C8_5f_specSurfShadowRamp>(),
      entry<C8E3v_specWall, C8_5f_decalGloss>(),
  };
}

}  // namespace cgprog::detail
