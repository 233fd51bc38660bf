// A function of 130 lines for CodeShape.LongFunctionsAreFound (scripts/long-functions.py):
// braces in strings, comments and a raw string must not end it early; the short ones after
// it must not be listed.
#include <string>

namespace fixture {

int made_long(int x) {
  const std::string closing = "}}";  // }
  const char* raw = R"(}{)";
  /* } */
  const auto twice = [](int v) { return 2 * v; };
  x += twice(0);
  x += twice(1);
  x += twice(2);
  x += twice(3);
  x += twice(4);
  x += twice(5);
  x += twice(6);
  x += twice(7);
  x += twice(8);
  x += twice(9);
  x += twice(10);
  x += twice(11);
  x += twice(12);
  x += twice(13);
  x += twice(14);
  x += twice(15);
  x += twice(16);
  x += twice(17);
  x += twice(18);
  x += twice(19);
  x += twice(20);
  x += twice(21);
  x += twice(22);
  x += twice(23);
  x += twice(24);
  x += twice(25);
  x += twice(26);
  x += twice(27);
  x += twice(28);
  x += twice(29);
  x += twice(30);
  x += twice(31);
  x += twice(32);
  x += twice(33);
  x += twice(34);
  x += twice(35);
  x += twice(36);
  x += twice(37);
  x += twice(38);
  x += twice(39);
  x += twice(40);
  x += twice(41);
  x += twice(42);
  x += twice(43);
  x += twice(44);
  x += twice(45);
  x += twice(46);
  x += twice(47);
  x += twice(48);
  x += twice(49);
  x += twice(50);
  x += twice(51);
  x += twice(52);
  x += twice(53);
  x += twice(54);
  x += twice(55);
  x += twice(56);
  x += twice(57);
  x += twice(58);
  x += twice(59);
  x += twice(60);
  x += twice(61);
  x += twice(62);
  x += twice(63);
  x += twice(64);
  x += twice(65);
  x += twice(66);
  x += twice(67);
  x += twice(68);
  x += twice(69);
  x += twice(70);
  x += twice(71);
  x += twice(72);
  x += twice(73);
  x += twice(74);
  x += twice(75);
  x += twice(76);
  x += twice(77);
  x += twice(78);
  x += twice(79);
  x += twice(80);
  x += twice(81);
  x += twice(82);
  x += twice(83);
  x += twice(84);
  x += twice(85);
  x += twice(86);
  x += twice(87);
  x += twice(88);
  x += twice(89);
  x += twice(90);
  x += twice(91);
  x += twice(92);
  x += twice(93);
  x += twice(94);
  x += twice(95);
  x += twice(96);
  x += twice(97);
  x += twice(98);
  x += twice(99);
  x += twice(100);
  x += twice(101);
  x += twice(102);
  x += twice(103);
  x += twice(104);
  x += twice(105);
  x += twice(106);
  x += twice(107);
  x += twice(108);
  x += twice(109);
  x += twice(110);
  x += twice(111);
  x += twice(112);
  x += twice(113);
  x += twice(114);
  x += twice(115);
  x += twice(116);
  x += twice(117);
  x += twice(118);
  x += twice(119);
  x += twice(120);
  x += twice(121);
  x += twice(122);
  return x + static_cast<int>(closing.size() + raw[0]);
}

int short_one(int x) { return x + 1; }

struct Holder {
  int member(int x) const { return x * 2; }
};

}  // namespace fixture
