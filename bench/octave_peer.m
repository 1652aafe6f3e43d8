% The MATLAB user's path: the paper model written again in GNU Octave and integrated with ode45.
%
% The same maths as bench/scipy_peer.py, from the paper and docs/model.md, not from the C++ code:
% the tip-mass mode shape (fzero on the frequency equation), the integrals (integral), the
% coefficients of eqs (25)-(26), the Sec 8 motion, the joints-locked impact of eq (18), ode45
% (Dormand-Prince 5(4), what a MATLAB user reaches for) and the metrics (t_a, peak, residual) from
% the solution on a 1e-4 s grid (interpolated between ode45's steps). It runs absorber-sim on the
% same inputs and compares.
%
%   octave-cli bench/octave_peer.m --sim build/absorber-sim [--t-end 100] [--rtol 1e-9|default]
%                                  [--sim-rtol 1e-9] [--speed 523.251] [--check]
%
% --rtol default: ode45's own tolerances (RelTol 1e-3, AbsTol 1e-6); otherwise RelTol = rtol and
% AbsTol = rtol x 1e-5, as the SciPy peer. --sim-rtol: absorber-sim's rtol (by default the same as
% --rtol, 1e-9 when --rtol is default). --check: exit 1 unless peak, t_a and residual agree to 1e-3.
% Wall times: Octave's is tic/toc around the two ode45 calls (the integration only); absorber-sim's is simulation_wall_time_s of its
% summary.json (one simulation, no process start-up).
1;
crash_dumps_octave_core(false);  % an interrupted run leaves no octave-workspace file behind

function p = params()
  % Table 1, Sec 8, docs/model.md
  p.L1 = 1.0; p.L2 = 1.0; p.E = 71e9; p.rho = 2710.0; p.h = 0.05; p.b = 0.03; p.mb = 0.3;
  p.rho2 = p.rho * p.h * p.b;
  p.EI = p.E * p.b * p.h^3 / 12.0;
  p.m0 = 0.05; p.t_impact = 10.0; p.threshold = 0.01;
end

function [u, du, d2u] = mode_shape(p)
  mu = p.mb / (p.rho2 * p.L2);
  f = @(l) 1 + cos(l) .* cosh(l) + mu * l .* (cos(l) .* sinh(l) - sin(l) .* cosh(l));
  lam = fzero(f, [0.5, 1.9], optimset('TolX', 1e-15));
  k = lam / p.L2;
  s = (cosh(lam) + cos(lam)) / (sinh(lam) + sin(lam));
  raw = @(x) cosh(k * x) - cos(k * x) - s * (sinh(k * x) - sin(k * x));
  c = 1.0 / raw(p.L2);
  u = @(x) c * raw(x);
  du = @(x) c * k * (sinh(k * x) + sin(k * x) - s * (cosh(k * x) - cos(k * x)));
  d2u = @(x) c * k * k * (cosh(k * x) + cos(k * x) - s * (sinh(k * x) + sin(k * x)));
end

function c = coefficients(p, m3, c2, rc3, r)
  [u, du, d2u] = mode_shape(p);
  q = @(f, a, b) integral(f, a, b, 'AbsTol', 1e-14, 'RelTol', 1e-12);
  B2 = p.rho2 * q(@(x) u(x).^2, 0, p.L2);
  B3 = p.rho2 * q(@(x) u(x) .* x, 0, p.L2);
  B4 = p.rho2 * q(@(x) u(x), 0, p.L2);
  c.k11 = p.EI * integral(@(x) d2u(x).^2, 0, p.L2, 'AbsTol', 1e-10, 'RelTol', 1e-12);
  ur = u(r); br = du(r); uL = u(p.L2);
  B1r = q(@(x) du(x).^2, 0, r);
  c.m11 = B2 + m3 * (ur^2 + br^2 * rc3^2) + p.mb * uL^2;
  izz = m3 * (2 * rc3)^2 / 12;
  c.m22 = izz + m3 * rc3^2;
  c.wphi = sqrt(c.k11 / c.m11);
  c.k22 = c.m22 * (c.wphi / 2)^2;  % 2:1 tuning
  c.c22 = c2; c.uL = uL; L1 = p.L1;
  % The q2-dependent coefficients as constant parts: b(q2) = x0 + xc cos(q2) + xs sin(q2), so
  % that the right-hand side does not call closures (slow in Octave) at each evaluation.
  c.b1_0 = m3 * rc3 * (br^2 * r - B1r); c.b1_c = m3 * L1 * br^2 * rc3; c.b1_s = m3 * L1 * B1r;
  c.b2 = m3 * rc3 * (br^2 * r - B1r);
  c.b3 = m3 * br * rc3 * (ur * br - B1r);
  c.b4 = 2 * c.b3;
  c.b5 = m3 * ur * rc3;
  c.b6_0 = m3 * (ur * r + br * rc3^2) + B3 + p.mb * uL * p.L2;
  c.b6_c = m3 * L1 * ur + L1 * B4 + p.mb * uL * L1;
  c.b6_s = -m3 * L1 * br * rc3;
  c.b7 = m3 * (ur * r + br * rc3^2) + B3 + p.mb * uL * p.L2;
  c.b8 = m3 * rc3 * (ur - br * r);
  c.b9_s = m3 * L1 * ur + L1 * B4; c.b9_c = m3 * L1 * br * rc3;
  c.b10_0 = m3 * rc3 * r; c.b10_c = m3 * rc3 * L1;
  c.b11 = m3 * rc3 * r;
end

function dy = rhs(t, y, c)
  % Sec 8's joint motion
  w1 = pi / 7; w2 = sqrt(2) / 5;
  q1d = 0.1 * w1 * cos(w1 * t); q1dd = -0.1 * w1^2 * sin(w1 * t);
  q2 = 0.1 * cos(w2 * t); q2d = -0.1 * w2 * sin(w2 * t); q2dd = -0.1 * w2^2 * cos(w2 * t);
  cq = cos(q2); sq = sin(q2);
  phi = y(1); phid = y(2); beta = y(3); betad = y(4);
  b1 = c.b1_0 + c.b1_c * cq + c.b1_s * sq;
  b6 = c.b6_0 + c.b6_c * cq + c.b6_s * sq;
  b9 = c.b9_s * sq + c.b9_c * cq;
  b10 = c.b10_0 + c.b10_c * cq;
  f1 = -(c.k11 - b1 * q1dd - c.b2 * q2dd) * phi + c.b3 * phid^2 + c.b5 * betad^2 ...
       - b6 * q1dd - c.b7 * q2dd + c.b8 * (q1d + q2d)^2 - b9 * q1d^2;
  f2 = -c.c22 * betad - (c.k22 - b10 * q1dd - c.b11 * q2dd) * beta;
  a11 = c.m11 - c.b4 * phi; a12 = -c.b5 * beta; a22 = c.m22;
  det = a11 * a22 - a12 * a12;
  dy = [phid; (a22 * f1 - a12 * f2) / det; betad; (a11 * f2 - a12 * f1) / det];
end

function out = simulate(p, design, speed, t_end, rtol)
  c = coefficients(p, design(1), design(2), design(3), design(4));
  if isempty(rtol)
    opts = odeset();  % ode45's defaults: RelTol 1e-3, AbsTol 1e-6
  else
    opts = odeset('RelTol', rtol, 'AbsTol', rtol * 1e-5);
  end
  f = @(t, y) rhs(t, y, c);
  start = tic(); cpu0 = cputime();
  [~, ya] = ode45(f, [0, p.t_impact], [0; 0; 1e-3; 0], opts);
  y = ya(end, :).';
  % Joints locked: the flexible mass matrix times the velocity jump equals h_II.
  a11 = c.m11 - c.b4 * y(1); a12 = -c.b5 * y(3); a22 = c.m22;
  h = p.m0 * speed * c.uL;
  det = a11 * a22 - a12 * a12;
  y(2) += a22 * h / det;
  y(4) += -a12 * h / det;
  [tb, yb] = ode45(f, [p.t_impact, t_end], y, opts);
  out.wall_s = toc(start); out.cpu_s = cputime() - cpu0;  % wall / cpu shows the machine's load
  out.steps = numel(tb) - 1 + rows(ya) - 1;
  % The metrics on a 1e-4 s grid (~280 points a period, as the SciPy peer), outside the timing.
  % Octave 7's ode45 keeps no interpolant (no deval) and its fixed-output-times path scans the
  % whole time list at every step (quadratic: far slower than the integration); so the grid is a
  % cubic Hermite interpolation of phi between the steps, from phi and phi' at each step.
  grid = (p.t_impact:1e-4:t_end).';
  grid = grid(grid < t_end);
  i = min(lookup(tb, grid), numel(tb) - 1);
  hs = tb(i + 1) - tb(i); s = (grid - tb(i)) ./ hs;
  phi = (2*s.^3 - 3*s.^2 + 1) .* yb(i, 1) + (s.^3 - 2*s.^2 + s) .* hs .* yb(i, 2) ...
      + (-2*s.^3 + 3*s.^2) .* yb(i + 1, 1) + (s.^3 - s.^2) .* hs .* yb(i + 1, 2);
  d = abs(c.uL * phi);
  above = find(d >= p.threshold);
  if isempty(above), out.ta = 0; else, out.ta = grid(above(end)) - p.t_impact; end
  out.peak = max(d);
  out.residual = max(d(grid >= t_end - 5.0));
end

function cc = ours(sim, design, speed, t_end, rtol)
  d = tempname(); mkdir(d);
  scen = struct('model', 'paper', 'impact', struct('speed_m_s', speed), ...
                'simulation', struct('t_end_s', t_end, 'rtol', rtol));
  fid = fopen([d '/s.json'], 'w'); fputs(fid, jsonencode(scen)); fclose(fid);
  cmd = sprintf('"%s" --scenario "%s/s.json" --out "%s" --quiet --set m3_kg=%.17g --set c2=%.17g --set rc3_m=%.17g --set r_m=%.17g', ...
                sim, d, d, design);
  start = tic();
  [status, text] = system(cmd);
  cc.wall_s = toc(start);
  if status ~= 0, error('absorber-sim failed (%d): %s', status, text); end
  j = jsondecode(fileread([d '/summary.json']));
  confirm_recursive_rmdir(false, 'local'); rmdir(d, 's');
  cc.peak = j.peak_endpoint_deflection_m; cc.ta = j.attenuation_time_s;
  cc.residual = j.residual_deflection_m; cc.sim_s = j.simulation_wall_time_s;
  cc.rhs = j.rhs_evaluations;
  if isfield(j, 'integrator'), cc.integrator = j.integrator; else, cc.integrator = '?'; end
end

function status = main(args)
  sim = ''; t_end = 100.0; rtol = 1e-9; sim_rtol = []; speed = 523.251; check = false;
  i = 1;
  while i <= numel(args)
    a = args{i};
    if strcmp(a, '--check'), check = true; i += 1; continue; end
    if i == numel(args), fprintf(2, 'octave_peer: %s needs a value\n', a); exit(2); end
    v = args{i + 1}; i += 2;
    switch a
      case '--sim', sim = v;
      case '--t-end', t_end = str2double(v);
      case '--rtol', if strcmp(v, 'default'), rtol = []; else, rtol = str2double(v); end
      case '--sim-rtol', sim_rtol = str2double(v);
      case '--speed', speed = str2double(v);
      otherwise, fprintf(2, 'octave_peer: unknown option %s\n', a); exit(2);
    end
  end
  if isempty(sim), fprintf(2, 'octave_peer: --sim PATH (absorber-sim) is required\n'); exit(2); end
  if isempty(sim_rtol), if isempty(rtol), sim_rtol = 1e-9; else, sim_rtol = rtol; end; end
  p = params();
  design = [0.1, 0.001, 0.2, 0.5];  % the Sec 8 absorber
  cc = ours(sim, design, speed, t_end, sim_rtol);
  printf('absorber-sim (%s, rtol %g, %g s): one simulation %.3f s (%d RHS); whole process %.3f s\n', ...
         cc.integrator, sim_rtol, t_end, cc.sim_s, cc.rhs, cc.wall_s);
  oc = simulate(p, design, speed, t_end, rtol);
  if isempty(rtol), label = 'default tolerances (RelTol 1e-3, AbsTol 1e-6)';
  else, label = sprintf('RelTol %g, AbsTol %g', rtol, rtol * 1e-5); end
  printf('Octave %s ode45 %s: one simulation %.2f s (%.2f s CPU, %d steps); ratio Octave / absorber-sim %.0f\n', ...
         OCTAVE_VERSION, label, oc.wall_s, oc.cpu_s, oc.steps, oc.wall_s / cc.sim_s);
  bad = {};
  names = {'peak', 'ta', 'residual'};
  for k = 1:3
    n = names{k};
    rel = abs(oc.(n) - cc.(n)) / max(abs(cc.(n)), 1e-300);
    printf('  %s: Octave %.9g  absorber-sim %.9g  relative difference %.2e\n', n, oc.(n), cc.(n), rel);
    if rel > 1e-3, bad{end + 1} = n; end
  end
  status = 0;
  if ~isempty(bad)
    printf('disagree beyond 1e-3: %s\n', strjoin(bad, ', '));
    if check, status = 1; end
  end
end

exit(main(argv()));
