# host: C++17 devices, scan session, calibration, compensation, files, the fringe command.

HOST_PKGS := opencv4 eigen3 libcamera libgpiod libusb-1.0 libdrm
HOST_PKG_CFLAGS := $(shell $(PKG_CONFIG) --cflags $(HOST_PKGS) 2>/dev/null)
# OpenCV: only the modules we use (its .pc lists all of them); zlib for height.tiff
# and the result manifests' CRC-32.
HOST_PKG_LIBS := -lopencv_calib3d -lopencv_imgcodecs -lopencv_imgproc -lopencv_core -lz \
	$(shell $(PKG_CONFIG) --libs libcamera libgpiod libusb-1.0 libdrm 2>/dev/null)
CXXFLAGS_HOST += $(HOST_PKG_CFLAGS)

HOST_SRCS := $(sort $(shell find host/src -name '*.cpp'))
HOST_OBJS := $(HOST_SRCS:%.cpp=$(B)/%.o)
HOST_A := $(B)/libfringe_host.a

FRINGE_SRCS := $(sort $(wildcard host/apps/fringe/*.cpp))
FRINGE_OBJS := $(FRINGE_SRCS:%.cpp=$(B)/%.o)
FRINGE_BIN := $(B)/bin/fringe

## host: the host library, the platforms and the fringe command
host: $(FRINGE_BIN)

$(B)/host/%.o: host/%.cpp
	$(call say,CXX,$<)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(CXXFLAGS_HOST) $(DEPFLAGS) -c $< -o $@

$(HOST_A): $(HOST_OBJS)
	$(call say,AR,$@)
	$(Q)rm -f $@ && $(AR) rcs $@ $^

# Link order: the command, the boards, the host, the core.
HOST_LINK := $(PLATFORM_AS) $(HOST_A) $(LIB_A) $(HOST_PKG_LIBS) -lpthread

$(FRINGE_BIN): $(FRINGE_OBJS) $(PLATFORM_AS) $(HOST_A) $(LIB_A)
	$(call say,LD,$@)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(LDFLAGS_SAN) -o $@ $(FRINGE_OBJS) $(HOST_LINK)

# The man page and the bash completion, made from the command's help texts.
FRINGE_MAN := $(B)/share/fringe.1
FRINGE_BASHCOMP := $(B)/share/fringe.bash
$(FRINGE_MAN): $(FRINGE_BIN) host/apps/fringe/help_to.sh
	@mkdir -p $(@D)
	$(Q)bash host/apps/fringe/help_to.sh man $(FRINGE_BIN) > $@
$(FRINGE_BASHCOMP): $(FRINGE_BIN) host/apps/fringe/help_to.sh
	@mkdir -p $(@D)
	$(Q)bash host/apps/fringe/help_to.sh bash $(FRINGE_BIN) > $@
# make install (libfringe/module.mk) also installs these.
install: $(FRINGE_BIN) $(FRINGE_MAN) $(FRINGE_BASHCOMP)

-include $(HOST_OBJS:.o=.d) $(FRINGE_OBJS:.o=.d)
