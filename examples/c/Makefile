# Builds the C examples and tests against the varistiff static library
# (cargo build -p varistiff-ffi --release first; `make -C examples/c` does it; PROFILE or
# VARISTIFF_PROFILE picks another cargo profile).
ROOT := $(abspath ../..)
# the cargo profile (scripts/test.sh sets VARISTIFF_PROFILE to build everything once)
PROFILE ?= $(or $(VARISTIFF_PROFILE),release)
LIBDIR := $(ROOT)/target/$(PROFILE)
CC = gcc
CXX = g++
CFLAGS ?= -std=c11 -O2 -Wall -Wextra -Werror -pedantic -g
CXXFLAGS ?= -std=c++17 -O2 -Wall -Wextra -Werror -pedantic -g
CPPFLAGS += -I$(ROOT)/include
# static linking: the examples run from any directory without LD_LIBRARY_PATH
LDLIBS := $(LIBDIR)/libvaristiff.a -lpthread -ldl -lm
BINS := closed_loop error_handling observer_errors rt_timing robot_loop ../cpp/closed_loop_cpp ../cpp/robot_loop_cpp

# cargo first (it knows whether the library is stale), then the binaries against it
all: lib
	$(MAKE) bins

bins: $(BINS)

lib:
	cd $(ROOT) && cargo build -p varistiff-ffi --profile $(PROFILE) --quiet

closed_loop: closed_loop.c $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDLIBS)

error_handling: error_handling.c $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDLIBS)

observer_errors: observer_errors.c $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDLIBS)

rt_timing: rt_timing.c $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CC) $(CPPFLAGS) $(CFLAGS) -D_GNU_SOURCE -o $@ $< $(LDLIBS)

robot_loop: robot_loop.c $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CC) $(CPPFLAGS) $(CFLAGS) -D_POSIX_C_SOURCE=199309L -o $@ $< $(LDLIBS)

../cpp/closed_loop_cpp: ../cpp/closed_loop.cpp $(ROOT)/include/varistiff.hpp $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -o $@ $< $(LDLIBS)

../cpp/robot_loop_cpp: ../cpp/robot_loop.cpp $(ROOT)/include/varistiff.hpp $(ROOT)/include/varistiff.h $(LIBDIR)/libvaristiff.a
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -o $@ $< $(LDLIBS)

# The error tests under valgrind memcheck: any invalid access or leak fails.
check: lib
	$(MAKE) error_handling closed_loop
	./error_handling
	valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect ./error_handling
	valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect ./closed_loop --joint vs_joint --preset 0.1 --duration 0.05 > /dev/null
	valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect ./closed_loop --joint vs_joint --preset 0.1 --duration 0.05 --integrator adaptive --rtol 1e-8 > /dev/null
	! ./closed_loop --joint vs_joint --duration 0.01 --integrator adaptive --rtol nan > /dev/null 2>&1
	$(MAKE) observer_errors
	valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect ./observer_errors $(ROOT)/python/varistiff/data/robots/planar_2r.urdf > /dev/null
	$(MAKE) robot_loop
	valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect ./robot_loop $(ROOT)/python/varistiff/data/robots/planar_2r.urdf --duration 0.05 --observer 50 > /dev/null
	$(MAKE) ../cpp/robot_loop_cpp
	valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect ../cpp/robot_loop_cpp $(ROOT)/python/varistiff/data/robots/planar_2r.urdf --duration 0.05 > /dev/null

clean:
	rm -f $(BINS)

.PHONY: all bins lib check clean
