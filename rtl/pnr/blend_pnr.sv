// Place-and-route harness of kernel `blend` in its low-area form (Serial = 1, 16 patches) for
// the iCE40 UP5K (scripts/hardware.sh): as stitch_pnr.sv, its inputs come from a shift register
// loaded through one pin and its registered outputs fold into one pin.
module blend_pnr (
  input  logic clk_i,
  input  logic rst_ni,
  input  logic scan_i,
  output logic fold_o
);

  logic [4:0]         frac, bit_depth;
  logic               global_mode, coef_we, in_valid, out_ready;
  logic [3:0]         coef_patch;
  logic [1:0]         coef_chan, coef_sel, in_chan;
  logic signed [63:0] coef_data;
  logic signed [15:0] p0, p1;
  logic [15:0]        in_patch;
  logic [35:0]        in_weight;
  localparam int unsigned InBits = 5 + 5 + 1 + 1 + 4 + 2 + 2 + 64 + 1 + 2 + 32 + 16 + 36 + 1;
  logic [InBits-1:0]  in_q;
  assign {frac, bit_depth, global_mode, coef_we, coef_patch, coef_chan, coef_sel, coef_data, in_valid,
          in_chan, p0, p1, in_patch, in_weight, out_ready} = in_q;

  logic               in_ready, out_valid;
  logic signed [15:0] out_data;
  logic [17:0]        out_q;

  always_ff @(posedge clk_i) begin
    in_q   <= {in_q[InBits-2:0], scan_i};
    out_q  <= {in_ready, out_valid, out_data};
    fold_o <= ^out_q;
  end

  blend #(.SampleWidth(16), .PatchBits(4), .Serial(1'b1)) u_blend (
    .clk_i,
    .rst_ni,
    .frac_i      (frac),
    .bit_depth_i (bit_depth),
    .global_i    (global_mode),
    .coef_we_i   (coef_we),
    .coef_patch_i(coef_patch),
    .coef_chan_i (coef_chan),
    .coef_sel_i  (coef_sel),
    .coef_data_i (coef_data),
    .in_valid_i  (in_valid),
    .in_ready_o  (in_ready),
    .in_chan_i   (in_chan),
    .in_p0_i     (p0),
    .in_p1_i     (p1),
    .in_patch_i  (in_patch),
    .in_weight_i (in_weight),
    .out_valid_o (out_valid),
    .out_ready_i (out_ready),
    .out_data_o  (out_data)
  );

endmodule
