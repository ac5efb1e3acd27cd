// Assertions, in the spirit of OpenTitan's prim_assert.sv: checked by Verilator (--assert) in
// every co-simulation, proven by yosys-smtbmc over the formal harnesses of rtl/formal/
// (read_verilog -formal defines FORMAL), dropped by synthesis. Immediate assertions in clocked
// blocks, so both Verilator and the Yosys frontend read them. A module using them has clk_i and
// rst_ni (active low); nothing is checked in reset or on the clock edge that leaves it.
`ifndef GV_ASSERT_SVH
`define GV_ASSERT_SVH

`ifdef FORMAL
  `define GV_ASSERTS_ON
`elsif VERILATOR
  `define GV_ASSERTS_ON
`endif

`ifdef GV_ASSERTS_ON
// The checking process: sensitive to the asynchronous reset too under Verilator, which otherwise
// reports rst_ni as used both ways (SYNCASYNCNET); the formal flow samples at clock edges only.
`ifdef VERILATOR
  `define GV_ASSERT_EDGE @(posedge clk_i or negedge rst_ni)
`else
  `define GV_ASSERT_EDGE @(posedge clk_i)
`endif
// GV_ASSERT(name, cond): cond holds at every clock edge out of reset.
`define GV_ASSERT(name, cond) \
  always `GV_ASSERT_EDGE if (rst_ni) name: assert (cond);
// GV_ASSERT_NEXT(name, pre, post): when pre held at the previous edge (out of reset), post holds
// at this one ($past(x) in post is x at the previous edge).
`define GV_ASSERT_NEXT(name, pre, post) \
  always `GV_ASSERT_EDGE if (rst_ni && $past(rst_ni) && $past(pre)) name: assert (post);
// GV_HANDSHAKE(name, valid, ready, data): once raised, valid stays high and data stays put
// until ready takes it (the valid/ready rule of every kernel port).
`define GV_HANDSHAKE(name, valid, ready, data) \
  `GV_ASSERT_NEXT(name``Held, (valid) && !(ready), (valid)) \
  `GV_ASSERT_NEXT(name``Stable, (valid) && !(ready), (data) == $past(data))
`else
`define GV_ASSERT(name, cond)
`define GV_ASSERT_NEXT(name, pre, post)
`define GV_HANDSHAKE(name, valid, ready, data)
`endif

`endif  // GV_ASSERT_SVH
