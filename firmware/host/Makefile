# Host build of the virtual servo device (protocol core + fake PCA9685).
#   make -C firmware/host            -> firmware/host/build/hsagait-virtual-servo
#   make -C firmware/host SANITIZE=1 -> built with AddressSanitizer + UBSan (what the tests use)
# The test suite compiles the same sources with the same flags into a temp folder
# (hsagait/hardware/virtual.py); this Makefile is for working by hand.
CXX ?= c++
CORE := ../hsagait_servo/src/core
SOURCES := host_main.cpp $(CORE)/codec.cpp $(CORE)/pca9685.cpp $(CORE)/servo_link.cpp
HEADERS := fake_pca9685.h $(wildcard $(CORE)/*.h)
CXXFLAGS := -std=c++17 -O2 -Wall -Wextra -Werror
ifeq ($(SANITIZE),1)
CXXFLAGS := -std=c++17 -O1 -g -Wall -Wextra -Werror -fsanitize=address,undefined -fno-sanitize-recover=all
endif
BUILD ?= build

$(BUILD)/hsagait-virtual-servo: $(SOURCES) $(HEADERS)
	mkdir -p $(BUILD)
	$(CXX) $(CXXFLAGS) -o $@ $(SOURCES)

clean:
	rm -rf $(BUILD)

.PHONY: clean
