# Builds the C example against whitted's static library and checks the header.
#
#   make            build libwhitted.a (cargo), fresnel_table and whitted
#   make run        ... and run both (whitted writes whitted.ppm)
#   make header-check   compile include/whitted.h alone as strict C99 and as C++
#
# Honours CARGO_TARGET_DIR (give it as an absolute path); the default is the workspace's target/.
ROOT := ../..
TARGET_DIR := $(if $(CARGO_TARGET_DIR),$(CARGO_TARGET_DIR),$(ROOT)/target)
LIB := $(TARGET_DIR)/release/libwhitted.a
CC ?= cc
CXX ?= c++
CFLAGS := -std=c99 -Wall -Wextra -pedantic -Werror
CXXFLAGS := -std=c++11 -Wall -Wextra -pedantic -Werror

.PHONY: all run lib header-check clean

all: fresnel_table whitted

lib:
	cd $(ROOT) && cargo rustc --release --features capi --crate-type staticlib

fresnel_table: fresnel_table.c $(ROOT)/include/whitted.h lib
	$(CC) $(CFLAGS) -I$(ROOT)/include fresnel_table.c $(LIB) -lm -lpthread -ldl -o fresnel_table

whitted: whitted.c whitted_scene.c whitted_scene.h $(ROOT)/include/whitted.h lib
	$(CC) $(CFLAGS) -ffp-contract=off -I$(ROOT)/include whitted.c whitted_scene.c $(LIB) -lm -lpthread -ldl -o whitted

run: fresnel_table whitted
	./fresnel_table
	./whitted

header-check:
	$(CC) $(CFLAGS) -fsyntax-only -x c $(ROOT)/include/whitted.h
	$(CXX) $(CXXFLAGS) -fsyntax-only -x c++ $(ROOT)/include/whitted.h

clean:
	rm -f fresnel_table whitted whitted.ppm
