# The explicitly vectorised kernels (core/simd_dispatch.h): each room's implementation header is
# compiled three times, for AVX-512 (x86-64-v4), AVX2 + FMA (x86-64-v3) and the baseline, and the
# CPU's best level is chosen at run time. FMA contraction is allowed in the vectorised sources only:
# those paths are compared with the reference to a stated tolerance, not bit for bit. -Wno-psabi:
# the 64-byte vector types never cross a non-inlined call in these files.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=x86-64-v4 WINDFX_COMPILER_HAS_X86_64_V4)
if(WINDFX_COMPILER_HAS_X86_64_V4 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(WINDFX_SIMD_LEVELS ON)
  # Every room's dispatch (and core's choice of level) knows the same levels were built.
  target_compile_definitions(windfx_warnings INTERFACE WINDFX_SIMD_V4 WINDFX_SIMD_V3)
else()
  set(WINDFX_SIMD_LEVELS OFF)
endif()

# windfx_simd_sources(TARGET STEM): adds STEM_portable.cpp, and STEM_v4.cpp and STEM_v3.cpp with
# their instruction sets when the compiler has them, to TARGET. Call it from the folder of STEM.
function(windfx_simd_sources target stem)
  target_sources(${target} PRIVATE ${stem}_portable.cpp)
  set_source_files_properties(${stem}_portable.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
  if(WINDFX_SIMD_LEVELS)
    target_sources(${target} PRIVATE ${stem}_v4.cpp ${stem}_v3.cpp)
    set_source_files_properties(${stem}_v4.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v4;-ffp-contract=fast;-Wno-psabi")
    set_source_files_properties(${stem}_v3.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v3;-ffp-contract=fast;-Wno-psabi")
  endif()
endfunction()
