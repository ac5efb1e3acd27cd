// Formal harness of fifo_sync, either storage (Ram; yosys-smtbmc, tests/formal.cmake): the environment keeps the
// caller's side of the contract (no push when full without a pop, no pop when empty); the
// queue's assertions (count, pointers) must then hold, and every value comes out in the order it
// went in: for any one push (an arbitrary index, anyconst), the pop of the same index returns
// its data.
`include "gv_assert.svh"

module fifo_sync_fv #(
  parameter int unsigned Width = 4,
  parameter int unsigned Depth = 4,
  parameter bit Ram = 1'b0
) (
  input logic             clk_i,
  input logic             rst_ni,
  input logic             clr_i,
  input logic             push_i,
  input logic [Width-1:0] data_i,
  input logic             pop_i
);

  logic [Width-1:0]       data_o;
  logic                   empty_o, full_o;
  logic [$clog2(Depth):0] count_o;
  fifo_sync #(.Width(Width), .Depth(Depth), .Ram(Ram)) dut (.*);

  initial assume (!rst_ni);
  always @(posedge clk_i) begin
    assume (clr_i || !(push_i && full_o && !pop_i));
    assume (clr_i || !(pop_i && empty_o));
  end

  // Order: the k-th push since the last clear is the k-th pop.
  (* anyconst *) logic [3:0] k;
  logic [3:0]       pushes_q, pops_q;
  logic [Width-1:0] kept_q;
  logic             kept_valid_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      pushes_q     <= '0;
      pops_q       <= '0;
      kept_valid_q <= 1'b0;
      kept_q       <= '0;
    end else if (clr_i) begin
      pushes_q     <= '0;
      pops_q       <= '0;
      kept_valid_q <= 1'b0;
    end else begin
      pushes_q <= pushes_q + 4'(push_i);
      pops_q   <= pops_q + 4'(pop_i);
      if (push_i && pushes_q == k) begin
        kept_q       <= data_i;
        kept_valid_q <= 1'b1;
      end
    end
  end
  `GV_ASSERT(InOrder, clr_i || !(pop_i && pops_q == k && kept_valid_q) || data_o == kept_q)
  `GV_ASSERT(CountMatches, clr_i || count_o == (($clog2(Depth)+1))'(pushes_q - pops_q))
  `GV_ASSERT(FlagsMatch, empty_o == (count_o == '0) && full_o == (count_o == ($clog2(Depth)+1)'(Depth)))

endmodule
