# The two samples built against an installed tessera through pkg-config — the whole recipe is
#   cc  -std=c11   embed.c   $(pkg-config --cflags --libs tessera) -o tessera-embed-c
#   c++ -std=c++17 embed.cpp $(pkg-config --cflags --libs tessera) -o tessera-embed-cpp
# Run from any directory (binaries land there):
#   PKG_CONFIG_PATH=/opt/tessera/lib/pkgconfig make -f /path/to/samples/embed/Makefile
# The rpath lets the programs find libtessera.so in a prefix outside the linker's path.
SRC := $(dir $(lastword $(MAKEFILE_LIST)))
PKG_CONFIG ?= pkg-config
CFLAGS ?= -O2 -Wall -Wextra
CXXFLAGS ?= -O2 -Wall -Wextra
TESSERA_CFLAGS = $(shell $(PKG_CONFIG) --cflags tessera)
TESSERA_LIBS = $(shell $(PKG_CONFIG) --libs tessera) -Wl,-rpath,$(shell $(PKG_CONFIG) --variable=libdir tessera)

all: tessera-embed-c tessera-embed-cpp

tessera-embed-c: $(SRC)embed.c $(SRC)scene_data.h
	$(CC) -std=c11 $(CFLAGS) $(TESSERA_CFLAGS) $< -o $@ $(TESSERA_LIBS)

tessera-embed-cpp: $(SRC)embed.cpp $(SRC)scene_data.h
	$(CXX) -std=c++17 $(CXXFLAGS) $(TESSERA_CFLAGS) $< -o $@ $(TESSERA_LIBS)

clean:
	rm -f tessera-embed-c tessera-embed-cpp

.PHONY: all clean
