// The translation unit that builds the unit tests' shared precompiled
// header (ento3d_test_pch in cmake/Ento3dHelpers.cmake); it has no code.
