// §8.5 on the torus: decal + gloss, geometric self-shadowing (step and ×8 ramp).
#include "programs/render_pairs.h"

namespace cgprog::detail {

std::vector<PairEntry> section85_pairs() {
  return {
      entry<C8E6v_torus, C8_5f_decalGloss>(),
      entry<C8E6v_torus, C8_5f_specSurfShadowStep>(),
      entry<C8E6v_torus, C8_5f_specSurfShadowRamp>(),
  };
}

}  // namespace cgprog::detail
