# Sanitizers for the asan preset: BODYBOOTH_SANITIZERS=address,undefined.
if(BODYBOOTH_SANITIZERS)
  add_compile_options(-fsanitize=${BODYBOOTH_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${BODYBOOTH_SANITIZERS})
endif()
