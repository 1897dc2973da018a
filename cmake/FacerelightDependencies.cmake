# Third-party dependencies, found once for the whole tree (names: shared/docs/ENVIRONMENT.md).
find_package(Threads REQUIRED)
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(Eigen3 3.3 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(dlib CONFIG REQUIRED)

# Debian 12's OpenColorIO 2.1 CMake config points its target at /include, which does not exist
# (ENVIRONMENT.md); pkg-config gives a correct imported target.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO>=2.1)
