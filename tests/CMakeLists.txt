include(GoogleTest)
set(BODYBOOTH_SAMPLE_DIR ${PROJECT_SOURCE_DIR}/tests/data/booth-s1)
