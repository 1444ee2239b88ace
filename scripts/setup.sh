#!/usr/bin/env bash
# Installs every Debian 12 package that vos needs to build, test and run its demo.
# Idempotent: packages already present are left alone; apt-get update runs only when
# something is missing. Pass --with-vtk to also install VTK 9 (optional benchmarks only),
# --with-mpi for Open MPI (the optional -DVOS_WITH_MPI=ON build).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libglm-dev libepoxy-dev libegl-dev libegl-mesa0 libgl-dev libgles-dev libgl1-mesa-dri libglfw3-dev
  nlohmann-json3-dev libcli11-dev libpng-dev zlib1g-dev libzstd-dev
  libjsoncpp-dev libpugixml-dev libtinygltf-dev
  libnifti2-dev libgdcm-dev dcm2niix libtbb-dev libmeshoptimizer-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 clang-format libfuzzer-14-dev
  libimgui-dev xvfb xauth
)
for arg in "$@"; do
  if [[ "$arg" == "--with-vtk" ]]; then packages+=(libvtk9-dev xvfb); fi
  if [[ "$arg" == "--with-mpi" ]]; then packages+=(libopenmpi-dev openmpi-bin); fi
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The viewer compiles Dear ImGui's GLFW/OpenGL 3 backends from libimgui-dev's examples
# (cmake/ImGui.cmake); minimal images that exclude /usr/share/doc from dpkg lack them.
backends=/usr/share/doc/libimgui-dev/examples/backends/imgui_impl_opengl3.cpp
if [[ ! -f $backends ]]; then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  echo "setup: reinstalling libimgui-dev with its example backends"
  $SUDO apt-get install -y -qq --reinstall --no-install-recommends \
    -o DPkg::Options::=--path-include=/usr/share/doc/libimgui-dev/* libimgui-dev
fi
