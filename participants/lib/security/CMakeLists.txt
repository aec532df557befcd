# vlrr_keystore: SROS2-layout DDS-Security keystores (OpenSSL libcrypto, topic registry); no DDS.
vlrr_add_library(vlrr_keystore SOURCES documents.cpp keystore.cpp DEPS vlrr_base OpenSSL::Crypto)
vlrr_add_test(test_keystore SOURCES keystore_test.cpp DEPS vlrr_keystore)
