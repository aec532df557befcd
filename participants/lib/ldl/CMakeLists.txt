# ldl: a sparse symmetric indefinite LDLᵀ registered as Ipopt's MA27 (kkt_ldl.hpp); its
# tests against dense Eigen and MUMPS sit with the NMPC (participants/lib/nmpc/kkt_ldl_test.cpp).
vlrr_add_library(vlrr_ldl SOURCES kkt_ldl.cpp DEPS PkgConfig::IPOPT)
