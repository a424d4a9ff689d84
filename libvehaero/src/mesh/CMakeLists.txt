vehaero_add_module(mesh
  PUBLIC_DEPS vehaero::core
  PRIVATE_DEPS PETSc::PETSc Scotch::scotch Boost::headers)
