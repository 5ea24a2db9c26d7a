# platform: the boards. sim (the virtual head) and rpi (the real one) are both
# linked into the fringe command, which picks one with --board.

PLATFORM_BOARDS := sim rpi
PLATFORM_AS := $(foreach p,$(PLATFORM_BOARDS),$(B)/libfringe_$(p).a)

define board_rules
$(1)_SRCS := $$(sort $$(wildcard platform/$(1)/*.cpp))
$(1)_OBJS := $$($(1)_SRCS:%.cpp=$$(B)/%.o)
$$(B)/libfringe_$(1).a: $$($(1)_OBJS)
	$$(call say,AR,$$@)
	@mkdir -p $$(@D)
	$$(Q)rm -f $$@ && $$(AR) rcs $$@ $$^
-include $$($(1)_OBJS:.o=.d)
endef
$(foreach p,$(PLATFORM_BOARDS),$(eval $(call board_rules,$(p))))

$(B)/platform/%.o: platform/%.cpp
	$(call say,CXX,$<)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(CXXFLAGS_HOST) $(DEPFLAGS) -c $< -o $@

OUT ?= out/demo
## demo: the main job on the simulated head: compensate, calibrate, scan the experiment scenes, accuracy table (OUT=dir)
demo:
	$(Q)$(MAKE) --no-print-directory deps
	$(Q)$(MAKE) --no-print-directory host
	$(Q)FRINGE=$(abspath $(FRINGE_BIN)) OUT=$(OUT) platform/sim/demo.sh
