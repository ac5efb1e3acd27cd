// The overlapping-patch mix shared by kernels `affine` and `blend` (docs/bitstream.md §10.2, §11):
// per entry k, y_k = sat(acc_k >>> frac); then out = (sum_k w_k * y_k + 128) >>> 8. It takes the
// kernel's input beat (valid, global, weights) and carries it alongside the kernel's own first
// stage, whose registered accumulators come in as acc_i; then two stages of its own, all
// advancing together with the kernel's pipe. A global beat uses entry 0 with weight 256.
module patch_mix #(
  parameter int unsigned SampleWidth = 16,
  parameter int unsigned WeightBits = 9,
  parameter int unsigned AccWidth = 64
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic                          advance_i,
  input  logic                          in_valid_i,   // the kernel's input beat
  input  logic                          global_i,
  input  logic [4*WeightBits-1:0]       in_weight_i,
  input  logic [4*AccWidth-1:0]         acc_i,     // a clock later: four signed accumulators, entry k at [k*AccWidth +: AccWidth]
  input  logic [4:0]                    frac_i,
  input  logic [4:0]                    bit_depth_i,  // B <= SampleWidth: saturate to B bits
  output logic                          valid_o,
  output logic signed [SampleWidth-1:0] data_o
);

  localparam int unsigned WeightedWidth = SampleWidth + WeightBits + 1;
  logic signed [AccWidth-1:0] sample_max, sample_min;  // 2^(B-1) - 1 and -2^(B-1)
  assign sample_max = (AccWidth'(1) <<< (bit_depth_i - 5'd1)) - 1;
  assign sample_min = -(AccWidth'(1) <<< (bit_depth_i - 5'd1));

  // Alongside the kernel's first stage: the beat's validity and weights.
  logic                  s0_valid_q;
  logic [WeightBits-1:0] s0_w_q [4];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      s0_valid_q <= 1'b0;
    end else if (advance_i) begin
      s0_valid_q <= in_valid_i;
    end
  end

  always_ff @(posedge clk_i) begin
    if (advance_i && in_valid_i) begin
      for (int k = 0; k < 4; k++)
        s0_w_q[k] <= global_i ? ((k == 0) ? WeightBits'(256) : '0) : in_weight_i[k*WeightBits +: WeightBits];
    end
  end

  // Stage 1: shift, saturate, weight.
  logic                            s1_valid_q;
  logic signed [WeightedWidth-1:0] s1_wy_q [4];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      s1_valid_q <= 1'b0;
    end else if (advance_i) begin
      s1_valid_q <= s0_valid_q;
    end
  end

  always_ff @(posedge clk_i) begin
    if (advance_i && s0_valid_q) begin
      for (int k = 0; k < 4; k++) begin
        logic signed [AccWidth-1:0] y;
        y = $signed(acc_i[k*AccWidth +: AccWidth]) >>> frac_i;
        if (y > sample_max) y = sample_max;
        if (y < sample_min) y = sample_min;
        s1_wy_q[k] <= WeightedWidth'($signed(y[SampleWidth-1:0])) * $signed({1'b0, s0_w_q[k]});
      end
    end
  end

  // Stage 2: the weighted sum, rounded.
  logic signed [WeightedWidth+1:0] sum;
  always_comb begin
    sum = (WeightedWidth+2)'(128);
    for (int k = 0; k < 4; k++) sum = sum + (WeightedWidth+2)'(s1_wy_q[k]);
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      valid_o <= 1'b0;
      data_o  <= '0;
    end else if (advance_i) begin
      valid_o <= s1_valid_q;
      if (s1_valid_q) data_o <= SampleWidth'(sum >>> 8);
    end
  end

endmodule
