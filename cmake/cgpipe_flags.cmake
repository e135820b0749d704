# Compiler flags shared by every cgpipe target, through the interface target cgpipe_flags.
add_library(cgpipe_flags INTERFACE)
add_library(cgpipe::flags ALIAS cgpipe_flags)
target_compile_options(cgpipe_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  # Bit-identical results between the scalar reference lanes and the SIMD lanes need
  # every multiply and add rounded on its own: no fused multiply-add contraction.
  -ffp-contract=off)
if(CGPIPE_WERROR)
  target_compile_options(cgpipe_flags INTERFACE -Werror)
endif()
if(CGPIPE_PORTABLE)
  target_compile_options(cgpipe_flags INTERFACE -march=x86-64-v2 -mtune=generic)
elseif(CGPIPE_NATIVE)
  target_compile_options(cgpipe_flags INTERFACE -march=native)
endif()
if(CGPIPE_SANITIZE)
  target_compile_options(cgpipe_flags INTERFACE -fsanitize=${CGPIPE_SANITIZE} -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(cgpipe_flags INTERFACE -fsanitize=${CGPIPE_SANITIZE})
endif()
