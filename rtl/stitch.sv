// Kernel `stitch`: the rounded average of a stitch group (docs/bitstream.md §9), one member
// sample per clock in, one average per group out:
//   avg = floor((sum + floor(n/2)) / n),  n = 2..16 members
// Pairs take (a + b + 1) >>> 1. Larger groups (cut-nodes) divide exactly by a reciprocal
// multiply with a one-step correction. Mirrors gv::stitch in model/stitch.cpp.
//
// Stream in: member values; in_last_i marks a group's last member, with in_count_i = n.
// Stream out: the group's average and n (the write-back unit stores it at every member).
module stitch #(
  parameter int unsigned SampleWidth = 16
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic                          in_valid_i,
  output logic                          in_ready_o,
  input  logic signed [SampleWidth-1:0] in_data_i,
  input  logic                          in_last_i,
  input  logic [4:0]                    in_count_i,
  output logic                          out_valid_o,
  input  logic                          out_ready_i,
  output logic signed [SampleWidth-1:0] out_data_o,
  output logic [4:0]                    out_count_o
);

  // |sum| < 16 * 2^(B-1) = 2^(B+3). The division works on u = sum + floor(n/2) + n * 2^(B+4) >= 0,
  // so floor(u / n) - 2^(B+4) is the floored quotient.
  localparam int unsigned SumWidth = SampleWidth + 5;
  localparam int unsigned UWidth = SampleWidth + 10;
  localparam int unsigned RecipShift = UWidth + 6;
  localparam logic [UWidth-1:0] BIAS = UWidth'(1) << (SampleWidth + 4);

  logic advance;
  assign advance    = !out_valid_o || out_ready_i;
  assign in_ready_o = advance;

  // Accumulate the members of the current group.
  logic signed [SumWidth-1:0] acc_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      acc_q <= '0;
    end else if (advance && in_valid_i) begin
      acc_q <= in_last_i ? '0 : acc_q + SumWidth'(in_data_i);
    end
  end

  // Stage 1: the group's u = sum + floor(n/2) + n * BIAS, and its divisor.
  logic              s1_valid_q;
  logic [UWidth-1:0] s1_u_q;
  logic [4:0]        s1_n_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      s1_valid_q <= 1'b0;
      s1_u_q     <= '0;
      s1_n_q     <= 5'd2;
    end else if (advance) begin
      s1_valid_q <= in_valid_i && in_last_i;
      if (in_valid_i && in_last_i) begin
        logic signed [SumWidth-1:0] sum;
        sum    = acc_q + SumWidth'(in_data_i) + SumWidth'($signed({1'b0, in_count_i[4:1]}));
        // The signed cast sign-extends; adding n * BIAS makes it non-negative.
        s1_u_q <= UWidth'(sum) + UWidth'(in_count_i) * BIAS;
        s1_n_q <= in_count_i;
      end
    end
  end

  // Reciprocals ceil(2^RecipShift / n), n = 2..16: constants folded at elaboration, no divider.
  localparam logic [63:0] ONE = 64'(1) << RecipShift;
  logic [RecipShift:0] recip;
  always_comb begin
    unique case (s1_n_q)
      5'd2: recip = (RecipShift+1)'((ONE + 64'd1) / 64'd2);
      5'd3: recip = (RecipShift+1)'((ONE + 64'd2) / 64'd3);
      5'd4: recip = (RecipShift+1)'((ONE + 64'd3) / 64'd4);
      5'd5: recip = (RecipShift+1)'((ONE + 64'd4) / 64'd5);
      5'd6: recip = (RecipShift+1)'((ONE + 64'd5) / 64'd6);
      5'd7: recip = (RecipShift+1)'((ONE + 64'd6) / 64'd7);
      5'd8: recip = (RecipShift+1)'((ONE + 64'd7) / 64'd8);
      5'd9: recip = (RecipShift+1)'((ONE + 64'd8) / 64'd9);
      5'd10: recip = (RecipShift+1)'((ONE + 64'd9) / 64'd10);
      5'd11: recip = (RecipShift+1)'((ONE + 64'd10) / 64'd11);
      5'd12: recip = (RecipShift+1)'((ONE + 64'd11) / 64'd12);
      5'd13: recip = (RecipShift+1)'((ONE + 64'd12) / 64'd13);
      5'd14: recip = (RecipShift+1)'((ONE + 64'd13) / 64'd14);
      5'd15: recip = (RecipShift+1)'((ONE + 64'd14) / 64'd15);
      5'd16: recip = (RecipShift+1)'((ONE + 64'd15) / 64'd16);
      default: recip = (RecipShift+1)'((ONE + 64'd1) / 64'd2);
    endcase
  end

  // Stage 2: quotient estimate, corrected by one step either way; then unbias.
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      out_valid_o <= 1'b0;
      out_data_o  <= '0;
      out_count_o <= '0;
    end else if (advance) begin
      out_valid_o <= s1_valid_q;
      if (s1_valid_q) begin
        logic [UWidth+RecipShift:0] prod;
        logic [UWidth-1:0] q;
        prod = (UWidth+RecipShift+1)'(s1_u_q) * (UWidth+RecipShift+1)'(recip);
        q = UWidth'(prod >> RecipShift);
        if (UWidth'(q) * UWidth'(s1_n_q) > s1_u_q) q = q - 1'b1;
        else if ((UWidth'(q) + 1'b1) * UWidth'(s1_n_q) <= s1_u_q) q = q + 1'b1;
        out_data_o  <= SampleWidth'(q - BIAS);
        out_count_o <= s1_n_q;
      end
    end
  end

endmodule
