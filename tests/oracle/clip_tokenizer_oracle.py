"""Reference ids for genzi::nn::ClipTokenizer from transformers 4.31's slow CLIPTokenizer.

Usage: clip_tokenizer_oracle.py OUT_DIR [SWEEP_STEP]

Writes, under OUT_DIR:
  sd15/  a tokenizer folder in the real SD1.5 format (pad_token "<|endoftext|>")
  sd2/   the same vocabulary in the SD2 format (pad_token "!", id 0)
  reference.json  {"prompts": [...], "sd15": {...}, "sd2": {...}} with, per folder, the pipeline's padded ids
                  (padding="max_length", max_length=77, truncation=True) and the unpadded content ids.

The vocabulary is small but real: the 256 byte symbols and their "</w>" forms in CLIP's order, then merges
learnt by plain BPE training (most frequent pair, ties broken by the pair's text) on the corpus words and a
word list, then the two special tokens, exactly as openai/CLIP builds its vocab from its merges.
ftfy must not be installed: the reference is transformers' BasicTokenizer fallback.
"""

import json
import os
import random
import sys
import unicodedata
from collections import Counter

import regex
from transformers import CLIPTokenizer
from transformers.models.clip.tokenization_clip import bytes_to_unicode

MERGE_COUNT = 600
SPECIALS = ["<|startoftext|>", "<|endoftext|>"]
PATTERN = regex.compile(
    r"""<\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+""", regex.IGNORECASE
)

WORDS = """a an the of and with in on at to for from by photo picture painting portrait of man woman person child
people standing sitting walking running jumping dancing holding looking smiling wearing red green blue yellow black
white orange purple pink brown gray golden silver dress shirt jacket hat shoes glasses table chair sofa bed lamp
window door wall floor ceiling room kitchen bedroom living office garden street city beach forest mountain river
lake sky sun moon night day morning evening light shadow high quality detailed realistic photorealistic render
cinematic lighting soft sharp focus bokeh background foreground 4k 8k hdr masterpiece best trending artstation
octane unreal engine studio natural warm cold beautiful old young tall short happy sad dog cat bird horse car
bicycle book cup bottle flower tree grass stone wood metal glass water fire snow rain cloud don't it's i'm we'll
they'd you've she's can't won't isn't café naïve résumé jalapeño über straße façade crème brûlée piñata
привет мир кот собака человек женщина мужчина дом улица 你好 世界 人 女人 男人 房间 日本 こんにちは 한국어
🙂 🙂 ❤️ 🔥 🔥 👍 εικόνα ΟΔΟΣ σοφία مرحبا שלום नमस्ते""".split()


def byte_alphabet():
    return list(bytes_to_unicode().values())


def encode_bytes(text):
    table = bytes_to_unicode()
    return "".join(table[b] for b in text.encode("utf-8"))


def train_merges(texts, count):
    """Plain BPE training on the CLIP pre-tokenizer's pieces of `texts` (lower-cased)."""
    pieces = Counter()
    for text in texts:
        for piece in PATTERN.findall(text.lower()):
            if piece not in SPECIALS:
                pieces[encode_bytes(piece)] += 1
    words = {tuple(piece[:-1]) + (piece[-1] + "</w>",): n for piece, n in pieces.items()}
    merges = []
    for _ in range(count):
        pairs = Counter()
        for word, n in words.items():
            for pair in zip(word, word[1:]):
                pairs[pair] += n
        if not pairs:
            break
        best = min(pairs, key=lambda pair: (-pairs[pair], pair))
        merges.append(best)
        merged = {}
        for word, n in words.items():
            out, i = [], 0
            while i < len(word):
                if i + 1 < len(word) and (word[i], word[i + 1]) == best:
                    out.append(word[i] + word[i + 1])
                    i += 2
                else:
                    out.append(word[i])
                    i += 1
            merged[tuple(out)] = merged.get(tuple(out), 0) + n
        words = merged
    return merges


def write_folder(folder, merges, pad_token):
    os.makedirs(folder, exist_ok=True)
    alphabet = byte_alphabet()
    vocab_list = alphabet + [symbol + "</w>" for symbol in alphabet]
    for first, second in merges:
        if first + second not in vocab_list:
            vocab_list.append(first + second)
    vocab_list += SPECIALS
    vocab = {token: index for index, token in enumerate(vocab_list)}
    with open(os.path.join(folder, "vocab.json"), "w", encoding="utf-8") as f:
        json.dump(vocab, f, ensure_ascii=False)
    with open(os.path.join(folder, "merges.txt"), "w", encoding="utf-8") as f:
        f.write("#version: 0.2\n")
        for first, second in merges:
            f.write(f"{first} {second}\n")

    def added(content):
        return {"content": content, "lstrip": False, "normalized": True, "rstrip": False, "single_word": False}

    # The layout of the SD1.5 / SD2 tokenizer folders: AddedToken objects, pad_token a plain string.
    config = {
        "add_prefix_space": False,
        "bos_token": dict(added("<|startoftext|>"), __type="AddedToken"),
        "do_lower_case": True,
        "eos_token": dict(added("<|endoftext|>"), __type="AddedToken"),
        "errors": "replace",
        "model_max_length": 77,
        "pad_token": pad_token,
        "tokenizer_class": "CLIPTokenizer",
        "unk_token": dict(added("<|endoftext|>"), __type="AddedToken"),
    }
    special_map = {
        "bos_token": added("<|startoftext|>"),
        "eos_token": added("<|endoftext|>"),
        "pad_token": pad_token,
        "unk_token": added("<|endoftext|>"),
    }
    with open(os.path.join(folder, "tokenizer_config.json"), "w", encoding="utf-8") as f:
        json.dump(config, f, indent=2)
    with open(os.path.join(folder, "special_tokens_map.json"), "w", encoding="utf-8") as f:
        json.dump(special_map, f, indent=2)


def assigned(cp):
    return unicodedata.category(chr(cp)) not in ("Cn", "Cs")


def handwritten_prompts():
    return [
        "",
        " ",
        "   \t\n  ",
        "a photo of a man",
        "A Photo Of A WOMAN",
        "a man and a woman standing in a living room, high quality, 4k",
        "a  man   and\ta\twoman\nin\r\na room",
        "a portrait of a woman, (masterpiece:1.2), [best quality], {detailed}",
        "Hello, World! How's it going?? Fine... really!!!",
        "wow!!! hi ! ! !!",
        "!",
        "!!",
        "!hello!",
        "don't stop, it's fine, I'm here, we'll go, they'd say, you've seen, she's gone",
        "DON'T IT'S I'M WE'LL THEY'D YOU'VE",
        "rock'n'roll o'clock 's 't 're ''s '' 'x",
        "'ſ and ſtraße 'ſs",
        "1234567890 3.14159 1,000,000 2024-01-31 12:30pm #1 $5 50% 1st 2nd",
        "١٢٣ ४५६ Ⅻ ½ ² ³ ①",
        "café naïve résumé jalapeño über straße façade crème brûlée piñata",
        "cafe\u0301 A\u030a \u212b e\u0308\u0301 \u1e9b\u0323",
        "ﬁnance ﬂower ﬀ Ǆ ǅ ǆ",
        "İstanbul ISTANBUL ıi",
        "ΟΔΟΣ ΣΑΣ. Σ ΌΣΟΣ σοφία ΣΟΦΙΑ",
        "Привет, мир! ЁЛКА ёлка Кот и собака",
        "你好世界",
        "一个男人和一个女人站在房间里",
        "日本語のテキスト、ひらがな カタカナ",
        "한국어 텍스트 입니다",
        "中文English混合text测试",
        "\uf900\uf901 \U0002f800 compat",
        "\U00020000\U0002a700 ext",
        "🙂🙂 ❤️ 🔥🔥🔥 👍🏽 👨‍👩‍👧 🏳️‍🌈",
        "a dog 🐕 and a cat 🐈 on a sofa",
        "\U0001fae8 shaking face",
        "control\x00chars\x07here\x1b[31mred\x1b[0m",
        "zero\u200bwidth\u200djoiner\ufeffbom\u00adsoft",
        "private\ue000use\U000f0000",
        "replacement\ufffdchar",
        "nbsp\u00a0ideo\u3000line\u2028para\u2029nel\x85vt\x0bff\x0cfs\x1cus\x1f",
        "en\u2002em\u2003thin\u2009hair\u200anarrow\u202fmath\u205fogham\u1680end",
        "مرحبا بالعالم",
        "שָׁלוֹם עולם",
        "नमस्ते दुनिया",
        "สวัสดีชาวโลก",
        "ελληνικά κείμενο",
        "<|endoftext|>",
        "<|startoftext|>",
        "a<|startoftext|>b<|endoftext|>c",
        "!<|endoftext|>!",
        "hello <|endoftext|> world",
        "<|ENDOFTEXT|> <|StartOfText|>",
        "<|ſtartoftext|>",
        "<|endoftext",
        "<|<|endoftext|>|>",
        "tab\tseparated\tvalues",
        "trailing space ",
        " leading space",
        "a,b;c:d.e!f?g",
        "...",
        "a...b---c___d",
        "(((nested)))",
        "email@example.com http://example.com/path?q=1&x=2",
        "C++ and C# and F#",
        "snake_case camelCase kebab-case",
        "\u0345\u0301a\u0345",
        "ﾃﾞｨｽﾌﾟﾚｲ ｱｲｳ",
        "ＦＵＬＬＷＩＤＴＨ １２３",
        "𝔣𝔯𝔞𝔨𝔱𝔲𝔯 𝐁𝐨𝐥𝐝",
    ]


def generated_prompts(rng):
    punctuation = [",", ".", "!", "?", ";", ":", "!!", "...", " -", "'s", "(", ")", "'"]
    prompts = []
    for _ in range(110):
        words = [rng.choice(WORDS) for _ in range(rng.randint(1, 14))]
        text = ""
        for word in words:
            if rng.random() < 0.3:
                word = word.upper() if rng.random() < 0.5 else word.capitalize()
            text += word
            if rng.random() < 0.25:
                text += rng.choice(punctuation)
            text += rng.choice([" ", " ", " ", "  ", "\t", "\n", ""])
        prompts.append(text)
    for repeat in (20, 40, 80):  # longer than 77 tokens: truncation
        prompts.append(", ".join(rng.choice(WORDS) for _ in range(repeat)))
    prompts.append("a photo of " * 30)
    prompts.append("!" * 200)
    prompts.append("9" * 120)
    return prompts


def sweep_prompts(step):
    """Assigned code points (Unicode 14, Python 3.11) in groups: cleaning, categories, NFC, lower-casing."""
    points = [cp for cp in range(0x21, 0x110000, step) if assigned(cp)]
    cased = [cp for cp in range(0x41, 0x20000) if assigned(cp) and chr(cp).lower() != chr(cp)]
    cased = cased[:: max(1, step // 10)]
    odd = [cp for cp in range(0x110000)
           if assigned(cp) and unicodedata.category(chr(cp)) in ("Zs", "Zl", "Zp", "Cc", "Cf", "Mn", "Me")]
    odd = odd[:: max(1, step // 20)]
    prompts = []
    for group_start in range(0, len(points), 24):
        group = points[group_start : group_start + 24]
        prompts.append("".join(chr(cp) for cp in group))
        prompts.append(" ".join(chr(cp) for cp in group))
    for group_start in range(0, len(cased), 24):
        group = cased[group_start : group_start + 24]
        prompts.append("".join(chr(cp) for cp in group))
        prompts.append(" ".join("x" + chr(cp) + chr(cp) for cp in group))
    for group_start in range(0, len(odd), 24):
        group = odd[group_start : group_start + 24]
        prompts.append("".join("a" + chr(cp) for cp in group))
    return prompts


def main():
    out_dir = sys.argv[1]
    step = int(sys.argv[2]) if len(sys.argv) > 2 else 211
    rng = random.Random(20240531)
    prompts = handwritten_prompts() + generated_prompts(rng) + sweep_prompts(step)
    merges = train_merges(WORDS + prompts[:200], MERGE_COUNT)

    reference = {"prompts": prompts}
    for name, pad in (("sd15", "<|endoftext|>"), ("sd2", "!")):
        folder = os.path.join(out_dir, name)
        write_folder(folder, merges, pad)
        tokenizer = CLIPTokenizer.from_pretrained(folder)
        assert tokenizer.fix_text is None, "ftfy is installed: the reference must be the BasicTokenizer fallback"
        padded = [tokenizer(p, padding="max_length", max_length=77, truncation=True)["input_ids"] for p in prompts]
        unpadded = [tokenizer(p, add_special_tokens=False)["input_ids"] for p in prompts]
        reference[name] = {
            "pad_id": tokenizer.pad_token_id,
            "bos_id": tokenizer.bos_token_id,
            "eos_id": tokenizer.eos_token_id,
            "vocab_size": tokenizer.vocab_size,
            "merge_count": len(tokenizer.bpe_ranks),
            "padded": padded,
            "ids": unpadded,
        }
    with open(os.path.join(out_dir, "reference.json"), "w", encoding="utf-8") as f:
        json.dump(reference, f)  # ensure_ascii: control characters and astral code points travel as \u escapes
    print(f"{len(prompts)} prompts, {len(merges)} merges")


if __name__ == "__main__":
    main()
