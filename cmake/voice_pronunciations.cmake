# The voice input's own pronunciations, configs/voice_pronunciations.dict, compiled into the library
# as a string literal (t4t_voice_pronunciations.inc in T4T_GENERATED_DIR), so that the decoder and
# scripts/voice_enroll.sh read one file. Written only when it changes; an edit reconfigures.
set(_t4t_pron ${CMAKE_CURRENT_LIST_DIR}/../configs/voice_pronunciations.dict)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_t4t_pron})
file(READ ${_t4t_pron} T4T_VOICE_PRONUNCIATIONS)
set(T4T_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(CONFIGURE OUTPUT ${T4T_GENERATED_DIR}/t4t_voice_pronunciations.inc
     CONTENT "R\"t4tdict(@T4T_VOICE_PRONUNCIATIONS@)t4tdict\"\n" @ONLY)
