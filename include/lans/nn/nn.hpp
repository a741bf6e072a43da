/// @file nn.hpp
/// @brief Umbrella header of lans::nn: layers, the recurrent backbone, SAC actor and critic, Adam, Polyak,
/// I/O.
///
/// Layout: a batch of B sequences of length L is a `features x (L*B)` column-major matrix,
/// time-major (column t*B + b); masks are 1 x L*B arrays (1 valid, 0 padded). Parameters and
/// gradients of each network are two flat vectors (params(), grads()).
///
/// Usage for one recurrent SAC step (benchmarks/nn/sac_step_work.hpp has every pass):
///
///     lans::nn::actor<float> pi(obs_dim, act_dim, seed);
///     lans::nn::critic<float> q1(obs_dim, act_dim, seed + 1), q1_target = q1;
///     lans::nn::adam<float> pi_opt(pi), q1_opt(q1);
///     pi.forward(obs, B, gen, &mask);                 // pi.action(), pi.log_prob(), pi.mean_action()
///     q1.forward(obs, act_replay, B, &mask);          // 1 x L*B Q values
///     q1.zero_grad(); q1.backward(dq);                // params: accumulates into q1.grads()
///     q1_opt.step(q1);
///     q1.forward(obs, pi.action(), B, &mask);         // frozen critic for the actor loss
///     q1.backward(dq_pi, lans::nn::grad_mode::input); // q1.action_grad(): act_dim x L*B, no param grads
///     pi.zero_grad(); pi.backward(d_action, d_logp);  // d_logp is 1 x L*B
///     pi_opt.step(pi);
///     lans::nn::polyak_update(q1_target, q1, 5e-3f);
///     lans::nn::save(stream, q1, q1_opt);  lans::nn::load(stream, q1, q1_opt);
///
/// Acting (no heap allocation per step):
///
///     auto s = pi.make_step_state();                  // once per episode stream; s.reset() at episode start
///     const auto& a = pi.act(obs_column, s, gen);     // or pi.act_deterministic(obs_column, s)
///
/// Threads: build with OpenMP (-DLANS_OPENMP=ON) and the backbone runs the two halves of an even
/// batch on two cores (an odd batch: its column-wise layers in two column halves), and
/// parallel_invoke() runs the twin critics' passes side by side; without OpenMP everything runs
/// serially with the same results. Call use_network_level_threading() once at start-up:
/// it turns Eigen's own GEMM threading off (it collapses when another process shares the cores);
/// OMP_WAIT_POLICY=passive helps on a shared machine. Call keep_freed_memory() once at start-up to keep
/// Eigen's GEMM buffers off mmap, and pin_product_blocking() so that the results do not depend on the
/// machine's L1 cache.
#pragma once

#include "lans/nn/actor.hpp"
#include "lans/nn/adam.hpp"
#include "lans/nn/backbone.hpp"
#include "lans/nn/concat.hpp"
#include "lans/nn/critic.hpp"
#include "lans/nn/dense.hpp"
#include "lans/nn/grad_clip.hpp"
#include "lans/nn/grad_mode.hpp"
#include "lans/nn/gru.hpp"
#include "lans/nn/layer_concepts.hpp"
#include "lans/nn/malloc_tuning.hpp"
#include "lans/nn/network_concepts.hpp"
#include "lans/nn/parallel.hpp"
#include "lans/nn/polyak.hpp"
#include "lans/nn/product_blocking.hpp"
#include "lans/nn/relu.hpp"
#include "lans/nn/sequential.hpp"
#include "lans/nn/serialize.hpp"
#include "lans/nn/types.hpp"
