% seed2dof.m - the seed's MATLAB scheme in GNU Octave: the peer of octave_ratio (make bench).
%
%   octave-cli --no-init-file --quiet tests/bench/seed2dof.m TEND
%
% The 2-DOF torsional model of ../shared/reference/seed-model.md as its MATLAB listing runs it:
% state x = [phi_r; phi_b; w_r; w_b] from rest, classic RK4 with h = 0.01 s, the forcing
% T_m = T_max sin(2 pi t / T) with pi = 3.1416 at t, t+h/2, t+h/2, t+h, the loop
% itime = 1 .. tend/h + 1 recording the state after each step. The parameters and the drive are
% those of drillhil's seed-lab preset (src/config/preset.c). The operations are written in the
% order of src/plant/seed2dof.c and plant_rk4 and t is accumulated (t = t + h) as the plant does,
% so that the final state can be compared with `drillhil batch --preset seed-lab --duration TEND`
% to rounding (tests/bench/octave_bench.sh). Prints
%   octave_seed2dof steps=N cpu_s=S phi_top=.. phi_bit=.. omega_top=.. omega_bit=..
% cpu_s is the CPU time of the loop alone (Octave's start-up excluded).
1;

function dx = seed_rhs(t, x, P)
  tm = P.tmax * sin(2 * P.pi_s * t / P.period);
  ts = P.k * (x(1) - x(2)) + P.c * (x(3) - x(4));
  fr = P.c_r * x(3) + P.t_cr * sign(x(3));
  fb = P.c_b * x(4) + P.t_cb * sign(x(4));
  dx = [x(3); x(4); (tm - ts - fr) / P.j_r; (ts - fb) / P.j_b];
end

args = argv();
if numel(args) ~= 1 || isnan(str2double(args{1})) || str2double(args{1}) < 0
  fprintf(stderr, 'usage: seed2dof.m TEND (simulated seconds)\n');
  exit(2);
end
tend = str2double(args{1});
P = struct('j_r', 0.518, 'j_b', 0.0318, 'k', 0.073, 'c', 0.0001, 'c_r', 0.18, 't_cr', 0.7, ...
           'c_b', 0.03, 't_cb', 0.4, 'tmax', 1.2, 'period', 2.0, 'pi_s', 3.1416);
h = 0.01;
n = round(tend / h) + 1;
x = zeros(4, 1);
rec = zeros(4, n);
t = 0;
c0 = cputime();
for itime = 1:n
  k1 = seed_rhs(t, x, P);
  k2 = seed_rhs(t + h / 2, x + h / 2 * k1, P);
  k3 = seed_rhs(t + h / 2, x + h / 2 * k2, P);
  k4 = seed_rhs(t + h, x + h * k3, P);
  x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  t = t + h;
  rec(:, itime) = x;
end
cpu = cputime() - c0;
printf('octave_seed2dof steps=%d cpu_s=%.3f phi_top=%.17g phi_bit=%.17g omega_top=%.17g omega_bit=%.17g\n', ...
       n, cpu, rec(1, n), rec(2, n), rec(3, n), rec(4, n));
% Octave 7 reports an execution_exception at exit when a script's own function is still defined.
clear -f seed_rhs
